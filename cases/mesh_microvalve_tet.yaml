# The microvalve of cases/microvalve.yaml on an unstructured tetrahedral gmsh mesh (scene: mesh):
# the whole 3.9 x 0.3 x 0.63 mm beam (no symmetry assumed), element size 0.3 mm along the beam
# and 0.1 mm at the clamps (mesh_microvalve_tet.geo: 732 tetrahedra), refined once on reading
# (mesh.refinement 2: 5856 tetrahedra, about 110k unknowns; a run of minutes), quadratic
# tetrahedra with face and interior bubbles and a discontinuous linear pressure
# (docs/elements.md).  T_critical_error_estimate comes from the mesh as drawn.
scene: mesh
model: 3d
geometry:
  mesh: mesh_microvalve_tet.msh   # gmsh -3 mesh_microvalve_tet.geo -o mesh_microvalve_tet.msh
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
