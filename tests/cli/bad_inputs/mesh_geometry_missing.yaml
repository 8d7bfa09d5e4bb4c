# scene mesh without its mesh file
scene: mesh
materials:
  beam: {type: lce}
