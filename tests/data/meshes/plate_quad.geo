// A plate (mm) [0, 2] x [0, 1] of 8 x 4 quadrilaterals (transfinite, recombined).
Point(1) = {0, 0, 0};
l[] = Extrude {2, 0, 0} { Point{1}; Layers{8}; };
s[] = Extrude {0, 1, 0} { Curve{l[1]}; Layers{4}; Recombine; };
e = 1e-6;
Physical Surface("plate") = {s[1]};
Physical Curve("bottom") = {l[1]};
Physical Curve("top") = {s[0]};
Physical Curve("left") = Curve In BoundingBox{-e, -e, -e, e, 1 + e, e};
Physical Curve("right") = Curve In BoundingBox{2 - e, -e, -e, 2 + e, 1 + e, e};
