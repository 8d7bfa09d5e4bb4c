# scene mesh: the microvalve's contact section (scene mesh has a walls list instead)
scene: mesh
geometry: {mesh: ../../data/meshes/valve.msh, unit: mm}
materials:
  beam: {type: lce}
contact: {enabled: true, gap: 0.35 mm}
