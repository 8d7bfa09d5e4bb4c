"""The microvalve beam and the LCE curve as every peer script uses them (bench_peers.py):
3.9 x 0.3 x 0.63 mm, both ends clamped; paper eq. 1 with alpha 0.26, beta 0.5, T_NI 80.5
degC, stress free at 52.4 degC.  Plain numbers only: a peer's start-up stays its own."""

LENGTH, WIDTH, HEIGHT = 3.9e-3, 0.3e-3, 0.63e-3
ALPHA, BETA, T_NI, T_REF = 0.26, 0.5, 80.5, 52.4


def order_stretch(T: float) -> float:
    """r(T) of paper eq. 1 (1 above T_NI)."""
    return 1.0 + BETA * max(0.0, 1.0 - T / T_NI) ** ALPHA
