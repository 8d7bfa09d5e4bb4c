# scene mesh: a triangle mesh with the 3d model
scene: mesh
model: 3d
geometry: {mesh: ../../data/meshes/plate_tri.msh, unit: mm}
materials:
  plate: {type: lce, director: [1, 0, 0]}
