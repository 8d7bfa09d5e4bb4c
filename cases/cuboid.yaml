# The free LCE block of the paper's Fig. 1b, heated uniformly: its stretches follow eq. 1.
scene: cuboid
lce:
  alpha: 0.26          # eq. 1 exponent (the paper's fit)
  beta: 0.5            # eq. 1 amplitude
  T_NI: 80.5           # degC, nematic-isotropic transition
  E: 60 kPa
  nu: 0.5              # incompressible: mixed u-p (Q2/P1disc)
  director: [0, 0, 1]
  convention: multiplicative
temperature:
  reference: 30        # degC: the mesh is drawn stress-free here
  final: 80.5          # degC
  steps: 10
model: 3d
geometry:
  size: 1 mm
mesh:
  refinement: 1
