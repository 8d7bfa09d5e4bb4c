// The microvalve's beam (mm), centred on the origin: length 3.9 along x, width 0.3 along y,
// height 0.63 along z; 8 x 2 x 2 hexahedra (coarse: for tests and `lce init mesh`).
// Regions: volume beam; surfaces ends (x = +-1.95, clamped) and sides (y = +-0.15, may touch
// the channel walls).
L = 3.9; W = 0.3; H = 0.63;
Point(1) = {-L/2, -W/2, -H/2};
l[] = Extrude {L, 0, 0} { Point{1}; Layers{8}; };
s[] = Extrude {0, W, 0} { Curve{l[1]}; Layers{2}; Recombine; };
v[] = Extrude {0, 0, H} { Surface{s[1]}; Layers{2}; Recombine; };
e = 1e-6;
Physical Volume("beam") = {v[1]};
Physical Surface("ends") = {Surface In BoundingBox{-L/2 - e, -W, -H, -L/2 + e, W, H},
                            Surface In BoundingBox{L/2 - e, -W, -H, L/2 + e, W, H}};
Physical Surface("sides") = {Surface In BoundingBox{-L, -W/2 - e, -H, L, -W/2 + e, H},
                             Surface In BoundingBox{-L, W/2 - e, -H, L, W/2 + e, H}};
