# The LCE microvalve of the paper's Figs. 2-3: a clamped LCE beam heated from 52.4 degC to the
# nematic-isotropic transition buckles sideways into a rigid channel wall.
scene: microvalve
lce:
  alpha: 0.26
  beta: 0.5
  T_NI: 80.5            # degC
  E: 60 kPa
  nu: 0.5               # incompressible: mixed u-p (Q2/P1disc)
  director: [0, 0, 1]   # along the 0.63 mm height
  convention: multiplicative   # additive reproduces the paper's UEXPAN (Euler 66.1 degC)
temperature:
  reference: 52.4       # degC, the beam is stress-free and straight here
  final: 80.5           # degC (T_NI)
  steps: 20
model: 3d               # or plane_stress (the length-width plane)
geometry:
  length: 3.9 mm        # between the clamps (x)
  width: 0.3 mm         # across the channel (y): the beam buckles across it
  height: 0.63 mm       # along the director (z)
clamp: full             # or free_height
contact:
  enabled: true
  gap: 0.35 mm          # (1 mm channel - 0.3 mm beam) / 2: the paper does not state it
  penalty: auto
  walls: both
mesh:
  refinement: 2         # T_critical within 0.01 degC of the extrapolated value (docs/microvalve_study.md)
  grading: 4.0          # toward the clamps: restores the convergence order of T_critical
analysis:
  imperfection: 2.5e-3  # A0 / width, the paper's imperfection in the first mode
  branch: 1             # buckle toward +y
