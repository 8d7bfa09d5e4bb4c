# scene mesh: a boundary condition that is not one (clmap for clamp)
scene: mesh
geometry: {mesh: ../../data/meshes/valve.msh, unit: mm}
materials:
  beam: {type: lce, E: 60 kPa, nu: 0.5, director: [0, 0, 1]}
boundaries:
  clamp_left: clmap
