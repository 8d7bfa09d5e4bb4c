// A box (mm) [0, 2] x [0, 1] x [0, 0.5] of 4 x 2 x 2 hexahedra (extruded layers, recombined).
Point(1) = {0, 0, 0};
l[] = Extrude {2, 0, 0} { Point{1}; Layers{4}; };
s[] = Extrude {0, 1, 0} { Curve{l[1]}; Layers{2}; Recombine; };
v[] = Extrude {0, 0, 0.5} { Surface{s[1]}; Layers{2}; Recombine; };
e = 1e-6;
Physical Volume("beam") = {v[1]};
Physical Surface("top") = {v[0]};
Physical Surface("bottom") = {s[1]};
Physical Surface("ends") = {Surface In BoundingBox{-e, -e, -e, e, 1 + e, 0.5 + e},
                            Surface In BoundingBox{2 - e, -e, -e, 2 + e, 1 + e, 0.5 + e}};
