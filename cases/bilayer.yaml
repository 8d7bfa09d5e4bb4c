# LCE/polystyrene bilayer (paper Fig. 6): a free LCE plate with a 986 nm film on top, heated
# from 30 degC.  The LCE contracts along its director (x) and stretches across it; the film
# (E_f h ~ 37x the plate's membrane stiffness) resists both, so a small plate curls into a
# saddle (convex toward the film along n, concave across it; lamination theory kappa ~
# 1.5 eps*/t_s) and a larger one toward a cylinder curved along n.
#
# Quarter plate (symmetry planes x = 0, y = 0, one point's u_z fixed), mixed Q2/P1disc LCE,
# the film as a Saint-Venant-Kirchhoff membrane on the top face.  Curvatures (1/m) on the
# film surface, positive convex toward the film; shape rule in lce_cli/scenes/bilayer.py.
scene: bilayer
lce:
  E: 0.24 MPa             # incompressible (nu = 0.5)
  director: [1, 0, 0]     # in-plane, along the length
  convention: multiplicative
temperature:
  reference: 30.0         # degC: flat and stress free
  final: 80.0
  steps: 10               # the path is smooth: 10 and 20 steps give the same curvatures
geometry:
  length: 2 mm            # along the director (lce sweep --param geometry.length)
  width: 2 mm             # across it (or aspect_ratio: length/width)
  thickness: 0.36 mm
film:
  thickness: 986 nm
  E: 3.25 GPa
  nu: 0.32
  model: membrane         # or resolved (Q2 layer, verification only: ~4x slower)
  bending: auto           # regularising film bending sized from the element size and the
                          # film's membrane force (= 100 x D_f here, D_f = E_f h^3/(12(1-nu^2)));
                          # suppresses mesh-scale wrinkling of the compressed film; each run
                          # reports its effect on kappa (warning above 1 %). A number: x D_f
mesh:
  element_size: 0.125 mm  # in-plane; with film.bending auto the film stays smooth to 80 degC
                          # here (at 0.25 mm it wrinkles at the element scale by 80 degC)
  thickness_elements: 2
analysis:
  rtol: 1.0e-5            # residual floor ~1e-6 of the load force (stiff film)
  stability: true         # lowest tangent eigenvalues at every step
  linear_solver: pardiso  # 2-7x faster than SuperLU on this plate-like mesh (SuperLU where
                          # MKL is missing)
study:
  report_temperatures: [70, 80]
  competing_shape: false  # true: start from a cylinder across the director at 80 degC
output:
  fields: [displacement]
