// Two stacked layers (mm): lower z in [0, 0.25], upper z in [0.25, 0.5], over [0, 2] x [0, 1].
// Tetrahedra. The interface z = 0.25 is tagged too (an interior surface).
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 2, 1, 0.25};
Box(2) = {0, 0, 0.25, 2, 1, 0.25};
BooleanFragments{ Volume{1}; Delete; }{ Volume{2}; Delete; }
e = 1e-6;
Physical Volume("lower") = {1};
Physical Volume("upper") = {2};
Physical Surface("bottom") = Surface In BoundingBox{-e, -e, -e, 2 + e, 1 + e, e};
Physical Surface("top") = Surface In BoundingBox{-e, -e, 0.5 - e, 2 + e, 1 + e, 0.5 + e};
Physical Surface("interface") = Surface In BoundingBox{-e, -e, 0.25 - e, 2 + e, 1 + e, 0.25 + e};
Physical Surface("ends") = {Surface In BoundingBox{-e, -e, -e, e, 1 + e, 0.5 + e},
                            Surface In BoundingBox{2 - e, -e, -e, 2 + e, 1 + e, 0.5 + e}};
Mesh.MeshSizeMax = 0.3;
