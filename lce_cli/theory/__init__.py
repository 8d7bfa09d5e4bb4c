"""Analytic and reference routes the scenes are checked against, kept out of ``scenes/`` so
that ``post/`` (plots of the analytic curves) needs no scene module.

* :mod:`.wrinkling_theory`: half-space and finite-depth film wrinkling, the free in-plane
  stretch of the substrate (pure functions).
* :mod:`.bilayer_theory`: A-B-D lamination and the finite-strain uniform-curvature route
  (pure functions).
* :mod:`.bilayer_strip`: the FE strip (a wide plate's homogeneous interior) that verifies the
  bilayer's 3D model against the cylinder route at 70-80 degC; it builds on the bilayer
  scene's plate, so it imports :mod:`lce_cli.scenes.bilayer`.
"""
