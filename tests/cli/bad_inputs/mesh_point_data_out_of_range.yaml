# scene mesh: the mesh's temperatures (30 to 80 degC) leave [reference, final] = [52.4, 80.5]
scene: mesh
geometry: {mesh: ../../data/meshes/box_fields.vtu, unit: mm}
materials:
  all: {type: lce, director: {cell_data: director}}
temperature:
  reference: 52.4
  final: 80.5
  field: {point_data: T}
