# Wrinkling of a stiff thin film on an LCE substrate (paper Fig. 5): heating contracts the
# LCE along its director (x); the bonded film is compressed and wrinkles with a wavelength
# set by the film/substrate stiffness ratio.
#
# 2D periodic cell (x-y plane): the substrate's free in-plane contraction along x is imposed
# as a tie offset (a free bilayer would curl: the film's membrane stiffness is ~100x the
# substrate's).  With model: plane_strain (F33 = 1, as the paper) the free stretch is
# rho^(3/4), rho = r(T)/r(30 degC), not rho itself: the film strain at 40 degC is 1.29 %
# instead of eq. 1's 1.71 % (generalized_plane_strain gives the latter).
scene: wrinkling
lce:
  alpha: 0.26
  beta: 0.5
  T_NI: 80.5              # degC
  E: 0.24 MPa             # substrate, nu = 0.5 (incompressible, mixed Q2/P1disc)
  nu: 0.5
  director: [1, 0, 0]     # in-plane, along the wrinkling direction x
  convention: multiplicative
temperature:
  reference: 30.0         # degC: flat and stress free
  final: 40.0             # degC
  steps: 20               # load steps of the post-buckling path
model: plane_strain       # or generalized_plane_strain (out-of-plane stretch follows eq. 1)
film:
  thickness: 400 nm       # the paper's 100, 200, 300, 400 nm (lce sweep --param film.thickness)
  # 3.25 GPa, not the paper's printed 32.5 GPa: only 3.25 GPa gives its 40 um wavelength at
  # h = 400 nm (lambda = 2 pi h (Ebar_f / 3 Ebar_s)^(1/3) = 39.1 um; 32.5 GPa gives 84.3 um).
  # 32.5 GPa remains a valid input.
  E: 3.25 GPa
  nu: 0.32                # compressible neo-Hookean film, no eigen-stretch
substrate:
  ratio: 100              # H/h: eps_c is within 0.03 % of the half-space value above ~80
  ratio_study: []         # e.g. [20, 40, 60, 80] adds Fig. 5a's FE points (~3 s each)
geometry:
  cell_wavelengths: 1     # wavelengths in the analysis (post-buckling) cell; > 1 also checks
                          # that the wide cell buckles at the same strain and wavelength
mesh:
  refinement: 1           # 16 Q2 elements per wavelength, 1 through the film, 10 graded in the
                          # substrate (eps_c +0.4 %, wavelength +0.1 %: bench/bench_wrinkling.py)
analysis:
  imperfection: 2.5e-3    # A0 / h: the critical mode as a geometric imperfection (paper)
