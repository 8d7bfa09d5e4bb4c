// A plate (mm) [0, 2] x [0, 1] of triangles.
SetFactory("OpenCASCADE");
Rectangle(1) = {0, 0, 0, 2, 1};
e = 1e-6;
Physical Surface("plate") = {1};
Physical Curve("left") = Curve In BoundingBox{-e, -e, -e, e, 1 + e, e};
Physical Curve("right") = Curve In BoundingBox{2 - e, -e, -e, 2 + e, 1 + e, e};
Physical Curve("bottom") = Curve In BoundingBox{-e, -e, -e, 2 + e, e, e};
Physical Curve("top") = Curve In BoundingBox{-e, 1 - e, -e, 2 + e, 1 + e, e};
Mesh.MeshSizeMax = 0.25;
