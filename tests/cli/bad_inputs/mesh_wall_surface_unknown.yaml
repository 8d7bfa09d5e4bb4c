# scene mesh: a wall that may touch a surface the mesh does not have
scene: mesh
geometry: {mesh: ../../data/meshes/valve.msh, unit: mm}
materials:
  beam: {type: lce}
walls:
  - {point: [0, 0.65 mm, 0], normal: [0, -1, 0], penalty: auto, surface: side}
