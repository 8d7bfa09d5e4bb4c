# scene mesh: a condition on a tagged surface inside the mesh (between two volumes)
scene: mesh
geometry: {mesh: ../../data/meshes/two_layer_tet.msh, unit: mm}
materials:
  lower: {type: lce, director: [1, 0, 0]}
  upper: {type: neo_hookean, E: 3.25 GPa, nu: 0.32}
boundaries:
  interface: clamp
