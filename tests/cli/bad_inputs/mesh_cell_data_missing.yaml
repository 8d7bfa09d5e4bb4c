# scene mesh: a director from cell data the mesh file does not have (directr)
scene: mesh
geometry: {mesh: ../../data/meshes/box_fields.vtu, unit: mm}
materials:
  all: {type: lce, director: {cell_data: directr}}
