# The microvalve of cases/microvalve.yaml rebuilt from a gmsh mesh (scene: mesh): what a user
# does for a device of their own.  The beam is the whole 3.9 x 0.3 x 0.63 mm body (no symmetry
# assumed), 128 hexahedra graded toward the clamps as the built-in scene's refinement 1
# (mesh_microvalve.geo), refined once on reading (mesh.refinement 2: 1024 hexahedra, 34k
# unknowns, as the built-in refinement 2), so T_critical_error_estimate comes from the mesh as
# drawn.  mesh_microvalve_tet.yaml is the same beam in tetrahedra.
scene: mesh
model: 3d
geometry:
  mesh: mesh_microvalve.msh   # gmsh -3 mesh_microvalve.geo -o mesh_microvalve.msh
  unit: mm
lce:
  alpha: 0.26
  beta: 0.5
  T_NI: 80.5
  convention: multiplicative
materials:
  beam: {type: lce, E: 60 kPa, nu: 0.5, director: [0, 0, 1]}   # along the 0.63 mm height
boundaries:
  clamp_left: clamp
  clamp_right: clamp
walls:                           # the channel walls 0.35 mm from each side face
  - {point: [0, -0.35 mm, 0], normal: [0, 1, 0], penalty: auto, surface: side_minus}
  - {point: [0, 0.65 mm, 0], normal: [0, -1, 0], penalty: auto, surface: side_plus}
temperature:
  reference: 52.4
  final: 80.5
  steps: 20
  field: uniform
mesh:
  refinement: 2                  # the file refined once: T_critical_error_estimate from the file
analysis:
  imperfection: 2.5e-3           # A0 / the body's smallest extent (the 0.3 mm width)
  branch: 1
