// The microvalve beam of cases/microvalve.yaml meshed with tetrahedra (unstructured, as a
// gmsh user would), finer toward the clamps; lengths in mm (geometry.unit: mm).
//   gmsh -3 mesh_microvalve_tet.geo -o mesh_microvalve_tet.msh
//   gmsh -3 -setnumber h 0.2 mesh_microvalve_tet.geo -o finer.msh
// Physical groups as mesh_microvalve.geo: volume "beam"; surfaces "clamp_left", "clamp_right",
// "side_minus", "side_plus", "bottom", "top".
SetFactory("OpenCASCADE");
If (!Exists(h)) h = 0.3; EndIf   // element size along the beam (mm); gmsh -setnumber h 0.2
If (!Exists(h_clamp)) h_clamp = h / 3; EndIf   // element size at the clamps (mm)
L = 3.9; b = 0.3; H = 0.63;
Box(1) = {0, 0, 0, L, b, H};
eps = 1e-6;
Physical Volume("beam") = {1};
Physical Surface("clamp_left") = Surface In BoundingBox {-eps, -eps, -eps, eps, b + eps, H + eps};
Physical Surface("clamp_right") = Surface In BoundingBox {L - eps, -eps, -eps, L + eps, b + eps, H + eps};
Physical Surface("side_minus") = Surface In BoundingBox {-eps, -eps, -eps, L + eps, eps, H + eps};
Physical Surface("side_plus") = Surface In BoundingBox {-eps, b - eps, -eps, L + eps, b + eps, H + eps};
Physical Surface("bottom") = Surface In BoundingBox {-eps, -eps, -eps, L + eps, b + eps, eps};
Physical Surface("top") = Surface In BoundingBox {-eps, -eps, H - eps, L + eps, b + eps, H + eps};
// element size: h_clamp at the clamp faces, growing to h over 0.6 mm
Field[1] = Distance;
Field[1].SurfacesList = {Surface In BoundingBox {-eps, -eps, -eps, eps, b + eps, H + eps},
                         Surface In BoundingBox {L - eps, -eps, -eps, L + eps, b + eps, H + eps}};
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = h_clamp;
Field[2].SizeMax = h;
Field[2].DistMin = 0;
Field[2].DistMax = 0.6;
Background Field = 2;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Optimize = 1;
