# A patterned-director sheet (scene: mesh): a free 6 x 1 x 0.2 mm LCE strip whose director
# turns from along the strip (x) at the bottom face to along the thickness (z) at the top
# (splay-bend).  Heated, the bottom contracts along x and the top extends across it: the strip
# bends into an arc of curvature 12 (a - c) / (pi^2 t) in the small-strain thin limit
# (a = rho - 1, c = rho^-1/2 - 1; docs/mesh.md derives it; tests check it within 2 %).
# No boundary condition: the scene holds the free body by a statically determinate 3-2-1
# support, so nothing but the eigen-stretch loads it.
scene: mesh
model: 3d
geometry:
  mesh: mesh_sheet.msh   # gmsh -3 mesh_sheet.geo -o mesh_sheet.msh
  unit: mm
lce:
  alpha: 0.26
  beta: 0.5
  T_NI: 80.5
materials:
  sheet:
    type: lce
    E: 60 kPa
    nu: 0.5
    director: {pattern: splay_bend, axis: z, from: 0, to: 0.2 mm, planar: [1, 0, 0]}
temperature:
  reference: 52.4
  final: 60
  steps: 10
