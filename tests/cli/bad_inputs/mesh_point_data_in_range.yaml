# scene mesh: a valid case with a director per cell and temperatures per node from the mesh file
scene: mesh
geometry: {mesh: ../../data/meshes/box_fields.vtu, unit: mm}
materials:
  all: {type: lce, director: {cell_data: director}}
temperature:
  reference: 30
  final: 80
  field: {point_data: T}
