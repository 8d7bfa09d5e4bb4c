// A free LCE strip with a splay-bend director through its thickness (cases/mesh_sheet.yaml):
// 6 mm long (x), 1 mm wide (y), 0.2 mm thick (z), hexahedra, lengths in mm.
//   gmsh -3 mesh_sheet.geo -o mesh_sheet.msh          (nx = 48, ny = 4, nz = 4)
// Physical groups: volume "sheet"; surfaces "bottom" (z = 0, planar director) and "top"
// (z = t, director along the thickness).
If (!Exists(nx)) nx = 48; EndIf
If (!Exists(ny)) ny = 4; EndIf
If (!Exists(nz)) nz = 4; EndIf
L = 6; w = 1; t = 0.2;
Point(1) = {0, 0, 0};
line[] = Extrude {L, 0, 0} { Point{1}; Layers{nx}; };
face[] = Extrude {0, w, 0} { Curve{line[1]}; Layers{ny}; Recombine; };
body[] = Extrude {0, 0, t} { Surface{face[1]}; Layers{nz}; Recombine; };
eps = 1e-6;
Physical Volume("sheet") = {body[1]};
Physical Surface("bottom") = Surface In BoundingBox {-eps, -eps, -eps, L + eps, w + eps, eps};
Physical Surface("top") = Surface In BoundingBox {-eps, -eps, t - eps, L + eps, w + eps, t + eps};
