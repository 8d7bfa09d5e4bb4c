# scene mesh: the mesh file is not a mesh
scene: mesh
geometry: {mesh: ../../data/meshes/not_a_mesh.msh, unit: mm}
materials:
  beam: {type: lce}
