// The microvalve's beam (mm) in the frame and with the region names of
// cases/mesh_microvalve.geo: x in [0, 3.9] (length), y in [0, 0.3] (width), z in [0, 0.63]
// (height); 8 x 2 x 2 hexahedra (coarse: for tests and `lce init mesh`).
// Regions: volume beam; surfaces clamp_left (x = 0), clamp_right (x = L), side_minus (y = 0),
// side_plus (y = b), bottom (z = 0), top (z = H).
L = 3.9; b = 0.3; H = 0.63;
Point(1) = {0, 0, 0};
l[] = Extrude {L, 0, 0} { Point{1}; Layers{8}; };
s[] = Extrude {0, b, 0} { Curve{l[1]}; Layers{2}; Recombine; };
v[] = Extrude {0, 0, H} { Surface{s[1]}; Layers{2}; Recombine; };
e = 1e-6;
Physical Volume("beam") = {v[1]};
Physical Surface("clamp_left") = Surface In BoundingBox{-e, -e, -e, e, b + e, H + e};
Physical Surface("clamp_right") = Surface In BoundingBox{L - e, -e, -e, L + e, b + e, H + e};
Physical Surface("side_minus") = Surface In BoundingBox{-e, -e, -e, L + e, e, H + e};
Physical Surface("side_plus") = Surface In BoundingBox{-e, b - e, -e, L + e, b + e, H + e};
Physical Surface("bottom") = Surface In BoundingBox{-e, -e, -e, L + e, b + e, e};
Physical Surface("top") = Surface In BoundingBox{-e, -e, H - e, L + e, b + e, H + e};
