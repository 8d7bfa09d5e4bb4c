// The microvalve beam of cases/microvalve.yaml as a gmsh geometry: hexahedra, graded toward
// the clamps like the built-in scene (mesh.grading 4), lengths in mm (geometry.unit: mm).
//   gmsh -3 mesh_microvalve.geo -o mesh_microvalve.msh            (k = 1: 128 hexahedra)
//   gmsh -3 -setnumber k 2 mesh_microvalve.geo -o fine.msh         (k = 2: 1024, 34k unknowns)
// Physical groups: volume "beam"; surfaces "clamp_left" (x = 0), "clamp_right" (x = L),
// "side_minus" (y = 0), "side_plus" (y = b), "bottom" (z = 0), "top" (z = H).
If (!Exists(k)) k = 1; EndIf   // the built-in mesh.refinement this mesh matches; gmsh -setnumber k 2
L = 3.9; b = 0.3; H = 0.63;
grading = 4.0;                 // last element of a half length / first (at the clamp)
nx = 8 * k; ny = 2 * k; nz = 4 * k;   // half length, full width, full height
ratio = grading^(1 / (nx - 1));
total = 0;
For i In {0 : nx - 1}
  total += ratio^i;
EndFor
// cumulative positions (fractions of L) of the element ends: graded half, mirrored half
half[] = {};
s = 0;
For i In {0 : nx - 1}
  s += ratio^i;
  half[] += {0.5 * s / total};
EndFor
positions[] = half[];
For i In {0 : nx - 2}
  positions[] += {1 - half[nx - 2 - i]};
EndFor
positions[] += {1};
layers[] = {};
For i In {1 : 2 * nx}
  layers[] += {1};
EndFor
Point(1) = {0, 0, 0};
line[] = Extrude {0, b, 0} { Point{1}; Layers{ny}; };
face[] = Extrude {0, 0, H} { Curve{line[1]}; Layers{nz}; Recombine; };
body[] = Extrude {L, 0, 0} { Surface{face[1]}; Layers{layers[], positions[]}; Recombine; };
eps = 1e-6;
Physical Volume("beam") = {body[1]};
Physical Surface("clamp_left") = Surface In BoundingBox {-eps, -eps, -eps, eps, b + eps, H + eps};
Physical Surface("clamp_right") = Surface In BoundingBox {L - eps, -eps, -eps, L + eps, b + eps, H + eps};
Physical Surface("side_minus") = Surface In BoundingBox {-eps, -eps, -eps, L + eps, eps, H + eps};
Physical Surface("side_plus") = Surface In BoundingBox {-eps, b - eps, -eps, L + eps, b + eps, H + eps};
Physical Surface("bottom") = Surface In BoundingBox {-eps, -eps, -eps, L + eps, b + eps, eps};
Physical Surface("top") = Surface In BoundingBox {-eps, -eps, H - eps, L + eps, b + eps, H + eps};
