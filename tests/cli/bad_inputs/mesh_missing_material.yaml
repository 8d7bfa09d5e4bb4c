# scene mesh: the mesh has volume regions lower and upper; upper gets no material
scene: mesh
geometry: {mesh: ../../data/meshes/two_layer_tet.msh, unit: mm}
materials:
  lower: {type: lce, E: 60 kPa, nu: 0.5, director: [1, 0, 0]}
