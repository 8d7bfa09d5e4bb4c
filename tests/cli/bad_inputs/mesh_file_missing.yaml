# scene mesh: the mesh file does not exist
scene: mesh
geometry: {mesh: no_such_mesh.msh, unit: mm}
materials:
  beam: {type: lce}
