# scene mesh: a splay-bend director with a misspelt key (form for from)
scene: mesh
geometry: {mesh: ../../data/meshes/valve.msh, unit: mm}
materials:
  beam:
    type: lce
    director: {pattern: splay_bend, axis: z, form: 0, to: 0.63 mm, planar: [1, 0, 0]}
