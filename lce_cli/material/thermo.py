"""The LCE thermoelastic curve (paper eq. 1) and the eigen-stretch it drives.

Eq. 1 gives the stretch along the director relative to the isotropic state,

    r(T) = 1 + beta (1 - T/T_NI)^alpha   for T < T_NI,      r = 1 above,

with T in degC (the paper's fit).  Across the director the material contracts as r^(-1/2)
(volume preserved).  The mesh is drawn at T_ref, so the stress-free stretch of the body
relative to its mesh is one of two conventions:

* ``multiplicative`` (default): F = F_e G, G = rho n(x)n + rho^(-1/2) (I - n(x)n),
  rho = r(T)/r(T_ref).  det G = 1, so the eigen-stretch itself is volume preserving.
* ``additive`` (what a small-strain UEXPAN accumulates, the paper's ABAQUS route):
  G = I + (r(T) - r_ref) n(x)n + (r(T)^(-1/2) - r_ref^(-1/2)) (I - n(x)n).  det G != 1.

dr/dT is infinite at T_NI (alpha < 1), so the analyses are driven by a load parameter that is
linear in r (smooth everywhere) and temperature is recovered by inverting eq. 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CONVENTIONS = ("multiplicative", "additive")


def order_stretch(temperature, alpha: float, beta: float, T_NI: float):
    """r(T) of eq. 1 (array-friendly); 1 at and above T_NI."""
    temperature = np.asarray(temperature, dtype=float)
    reduced = np.clip(1.0 - temperature / T_NI, 0.0, None)
    return 1.0 + beta * reduced**alpha


def temperature_from_order_stretch(r, alpha: float, beta: float, T_NI: float):
    """Inverse of eq. 1 on T <= T_NI: T = T_NI (1 - ((r - 1)/beta)^(1/alpha))."""
    r = np.asarray(r, dtype=float)
    reduced = np.clip((r - 1.0) / beta, 0.0, None) ** (1.0 / alpha)
    return T_NI * (1.0 - reduced)


def unit_director(director) -> np.ndarray:
    director = np.asarray(director, dtype=float)
    norm = np.linalg.norm(director)
    if norm == 0.0:
        raise ValueError("director has zero length")
    return director / norm


def eigen_stretch(r, r_ref: float, director, convention: str = "multiplicative") -> np.ndarray:
    """The stress-free stretch tensor G (3x3) at order stretch r relative to the mesh at r_ref."""
    if not r > 0.0:  # far outside the load range (an arclength corrector wandering off):
        return np.full((3, 3), np.nan)  # NaN makes Newton fail and the step is cut back
    n = unit_director(director)
    along = np.outer(n, n)
    across = np.eye(3) - along
    if convention == "multiplicative":
        rho = r / r_ref
        return rho * along + rho**-0.5 * across
    if convention == "additive":
        return np.eye(3) + (r - r_ref) * along + (r**-0.5 - r_ref**-0.5) * across
    raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")


@dataclass(frozen=True)
class ThermalLoad:
    """Maps the smooth load parameter s in [0, 1] to r, T and the eigen-stretch.

    r(s) = r_ref + s (r_final - r_ref), linear in r, so every derivative stays bounded at T_NI.
    When T_final is above T_NI the path ends at r = 1 (T_NI): eq. 1 is flat beyond it.
    """

    alpha: float
    beta: float
    T_NI: float
    T_reference: float
    T_final: float
    director: tuple[float, float, float]
    convention: str = "multiplicative"

    @property
    def r_reference(self) -> float:
        return float(order_stretch(self.T_reference, self.alpha, self.beta, self.T_NI))

    @property
    def r_final(self) -> float:
        return float(order_stretch(self.T_final, self.alpha, self.beta, self.T_NI))

    def order_stretch_at(self, load_parameter: float) -> float:
        return self.r_reference + load_parameter * (self.r_final - self.r_reference)

    def temperature_at(self, load_parameter: float) -> float:
        return float(
            temperature_from_order_stretch(
                self.order_stretch_at(load_parameter), self.alpha, self.beta, self.T_NI
            )
        )

    def load_parameter_at(self, temperature: float) -> float:
        r = float(order_stretch(temperature, self.alpha, self.beta, self.T_NI))
        return (r - self.r_reference) / (self.r_final - self.r_reference)

    def eigen_stretch_at(self, load_parameter: float) -> np.ndarray:
        return eigen_stretch(
            self.order_stretch_at(load_parameter), self.r_reference, self.director, self.convention
        )

    def eigen_strain_across(self, load_parameter: float) -> float:
        """Engineering eigen-strain across the director (> 0 on heating: r^-1/2 grows)."""
        r, r_ref = self.order_stretch_at(load_parameter), self.r_reference
        if self.convention == "multiplicative":
            return (r / r_ref) ** -0.5 - 1.0
        return r**-0.5 - r_ref**-0.5
