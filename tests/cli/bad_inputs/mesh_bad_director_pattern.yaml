# scene mesh: a director pattern that does not exist
scene: mesh
geometry: {mesh: ../../data/meshes/valve.msh, unit: mm}
materials:
  beam:
    type: lce
    director: {pattern: twisted, axis: z, from: 0, to: 0.63 mm, start: [1, 0, 0], twist: 90}
