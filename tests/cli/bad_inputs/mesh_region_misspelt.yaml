# scene mesh: a boundary names a surface the mesh does not have (clamp_lft for clamp_left)
scene: mesh
geometry: {mesh: ../../data/meshes/valve.msh, unit: mm}
materials:
  beam: {type: lce, E: 60 kPa, nu: 0.5, director: [0, 0, 1]}
boundaries:
  clamp_lft: clamp
