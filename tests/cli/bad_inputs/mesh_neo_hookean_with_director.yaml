# scene mesh: a thermally passive material given a director
scene: mesh
geometry: {mesh: ../../data/meshes/two_layer_tet.msh, unit: mm}
materials:
  lower: {type: lce, director: [1, 0, 0]}
  upper: {type: neo_hookean, E: 3.25 GPa, nu: 0.32, director: [0, 0, 1]}
