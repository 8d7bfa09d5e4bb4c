"""Director and temperature fields: the eigen-stretch G at every quadrature point.

A device's director need not be uniform: LCE sheets are made with a director that twists or
splays through their thickness, or circles an axis, and heating may come from one face.  The
eigen-stretch of paper eq. 1 then varies in space,

    G(X, s) = G(r(T(X, s)), r_ref, n(X)),     T(X, s) = T_ref + w(X) (T_ramp(s) - T_ref),

with the director pattern n(X) and the temperature weight w(X) in [0, 1] (w = 1: the ramp
temperature).  Everything here is pure and vectorised: ``points`` are (3, ...) arrays of
reference coordinates (the quadrature points of a region's elements,
:meth:`lce_cli.forms.mixed.MixedAssembler.point_coordinates`), directors come back as unit
vectors (3, ...), weights as (...), eigen-stretches as (3, 3, ...).

Outside the coordinate range [start, end] of a through-thickness pattern the director keeps
its end value (clipped), so a patterned layer inside a larger body is described by its own
range.  A point on the axis of an azimuthal or radial pattern (where the pattern has no
direction) gets the axis itself.

:class:`FieldLoad` wraps a :class:`~lce_cli.material.thermo.ThermalLoad` (the curve and the
heating ramp) with a region's directors and weights at its quadrature points; it is what
:class:`lce_cli.model.Region` takes as ``load`` for a field, and reports the ramp's temperature
like the uniform load.
"""

from __future__ import annotations

import numpy as np

from lce_cli.material.thermo import CONVENTIONS, ThermalLoad, order_stretch

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def axis_vector(axis) -> np.ndarray:
    """Unit 3-vector of ``axis``: 'x' | 'y' | 'z' or any non-zero 3-vector."""
    if isinstance(axis, str):
        if axis.lower() not in _AXES:
            raise ValueError(f"axis must be x, y, z or a 3-vector, got {axis!r}")
        return np.array(_AXES[axis.lower()])
    vector = np.asarray(axis, dtype=float).ravel()
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise ValueError(f"axis must be x, y, z or a 3-vector, got {axis!r}")
    norm = np.linalg.norm(vector)
    if norm == 0.0:
        raise ValueError("axis has zero length")
    return vector / norm


def _points(points) -> np.ndarray:
    points = np.asarray(points, dtype=float)
    if points.ndim == 0 or points.shape[0] != 3:
        raise ValueError(f"points must have shape (3, ...), got {points.shape}")
    return points


def _along(points: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """The coordinate of every point along the unit vector (shape points.shape[1:])."""
    return np.tensordot(unit, points, axes=(0, 0))


def _expand(vector: np.ndarray, shape: tuple) -> np.ndarray:
    return vector.reshape((3,) + (1,) * len(shape))


def _fraction(coordinate: np.ndarray, start: float, end: float) -> np.ndarray:
    """(c - start) / (end - start) clipped to [0, 1]: where in the pattern's range c is."""
    start, end = float(start), float(end)
    if end == start:
        raise ValueError("a pattern's start and end coordinates must differ")
    return np.clip((coordinate - start) / (end - start), 0.0, 1.0)


def _in_plane(vector, unit_axis: np.ndarray, name: str) -> np.ndarray:
    """The unit vector of ``vector``, which must be normal to the axis (not silently
    projected: a director given slightly off the plane is more likely a typing error)."""
    vector = np.asarray(vector, dtype=float).ravel()
    if vector.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector")
    norm = np.linalg.norm(vector)
    if norm == 0.0:
        raise ValueError(f"{name} has zero length")
    vector = vector / norm
    if abs(vector @ unit_axis) > 1e-9:
        raise ValueError(f"{name} must be normal to the pattern's axis")
    return vector


def constant_director(points, direction) -> np.ndarray:
    """The unit ``direction`` at every point (3, ...)."""
    points = _points(points)
    unit = axis_vector(direction)
    return np.broadcast_to(_expand(unit, points.shape[1:]), points.shape).copy()


def twisted_nematic(points, axis, start: float, end: float, start_direction,
                    twist_degrees: float) -> np.ndarray:
    """Twisted nematic through the coordinate along ``axis``: in the plane normal to it the
    director turns from ``start_direction`` at coordinate ``start`` by ``twist_degrees``
    (right-handed about +axis), linearly in the coordinate, to its value at ``end``:
    n = cos(phi) n0 + sin(phi) (a x n0), phi = twist (c - start) / (end - start)."""
    points = _points(points)
    unit_axis = axis_vector(axis)
    n0 = _in_plane(start_direction, unit_axis, "start_direction")
    phi = np.deg2rad(float(twist_degrees)) * _fraction(_along(points, unit_axis), start, end)
    shape = points.shape[1:]
    return (np.cos(phi) * _expand(n0, shape)
            + np.sin(phi) * _expand(np.cross(unit_axis, n0), shape))


def splay_bend(points, axis, start: float, end: float, planar) -> np.ndarray:
    """Splay-bend through the coordinate along ``axis``: the director turns in the plane of
    ``planar`` and the axis from ``planar`` at ``start`` to the axis at ``end``:
    n = cos(theta) planar + sin(theta) a, theta = 90 deg (c - start) / (end - start)."""
    points = _points(points)
    unit_axis = axis_vector(axis)
    unit_planar = _in_plane(planar, unit_axis, "planar")
    theta = 0.5 * np.pi * _fraction(_along(points, unit_axis), start, end)
    shape = points.shape[1:]
    return np.cos(theta) * _expand(unit_planar, shape) + np.sin(theta) * _expand(unit_axis, shape)


def _normalised_or_axis(vectors: np.ndarray, points: np.ndarray, center: np.ndarray,
                        unit_axis: np.ndarray) -> np.ndarray:
    """vectors / |vectors|, and the axis where a vector vanishes (a point on the axis): zero
    relative to the extent of the points about the centre (round-off of a point on it)."""
    length = np.linalg.norm(vectors, axis=0)
    extent = float(np.max(np.linalg.norm(points - center, axis=0), initial=0.0))
    on_axis = length <= 1e-12 * max(extent, np.finfo(float).tiny)
    safe = np.where(on_axis, 1.0, length)
    unit = vectors / safe
    return np.where(on_axis, _expand(unit_axis, length.shape), unit)


def azimuthal(points, center, axis) -> np.ndarray:
    """Circles about the axis through ``center``: n = a x (X - center), normalised."""
    points = _points(points)
    unit_axis = axis_vector(axis)
    c = _expand(np.asarray(center, dtype=float).ravel(), points.shape[1:])
    relative = points - c
    tangent = np.cross(unit_axis, relative, axisb=0, axisc=0)
    return _normalised_or_axis(tangent, points, c, unit_axis)


def radial(points, center, axis) -> np.ndarray:
    """Rays away from the axis through ``center``: n = (X - center) without its component along
    the axis, normalised."""
    points = _points(points)
    unit_axis = axis_vector(axis)
    shape = points.shape[1:]
    c = _expand(np.asarray(center, dtype=float).ravel(), shape)
    relative = points - c
    outward = relative - _along(relative, unit_axis) * _expand(unit_axis, shape)
    return _normalised_or_axis(outward, points, c, unit_axis)


def linear_weight(points, axis, coordinates, rises) -> np.ndarray:
    """Temperature weight linear in the coordinate along ``axis``: w0 at c0, w1 at c1
    (``coordinates`` = (c0, c1), ``rises`` = (w0, w1)), clipped to [0, 1]: a heated face."""
    points = _points(points)
    c0, c1 = (float(value) for value in coordinates)
    w0, w1 = (float(value) for value in rises)
    if c0 == c1:
        raise ValueError("the two coordinates of a linear temperature field must differ")
    coordinate = _along(points, axis_vector(axis))
    return np.clip(w0 + (w1 - w0) * (coordinate - c0) / (c1 - c0), 0.0, 1.0)


def point_data_weight(temperature, T_reference: float, T_final: float,
                      tolerance: float = 1e-9) -> np.ndarray:
    """w = (T - T_ref) / (T_final - T_ref) of temperatures given for the final state (degC),
    e.g. per-node data of the mesh file interpolated to the points
    (:meth:`lce_cli.forms.mixed.MixedAssembler.interpolate_vertex_values`).

    Raises ValueError when w leaves [0, 1] by more than ``tolerance``: the field must lie
    between the reference and the final ramp temperature (the load scales it, it cannot
    exceed the ramp)."""
    temperature = np.asarray(temperature, dtype=float)
    span = float(T_final) - float(T_reference)
    if span == 0.0:
        raise ValueError("T_final equals T_reference: no heating to weight")
    weight = (temperature - float(T_reference)) / span
    if not np.all(np.isfinite(weight)):
        raise ValueError("the temperature data are not all finite")
    low, high = float(weight.min(initial=0.0)), float(weight.max(initial=0.0))
    if low < -tolerance or high > 1.0 + tolerance:
        bad = temperature.ravel()[np.argmax(np.abs(weight.ravel() - 0.5))]
        raise ValueError(
            f"the temperature data must lie between T_reference = {T_reference} and "
            f"T_final = {T_final} (weight in [0, 1]); found {bad:g} (weight "
            f"{(bad - T_reference) / span:.3g})")
    return np.clip(weight, 0.0, 1.0)


def eigen_stretch_field(r, r_ref: float, directors, convention: str = "multiplicative"
                        ) -> np.ndarray:
    """G (3, 3, ...) of :func:`lce_cli.material.thermo.eigen_stretch` at every point: unit
    ``directors`` (3, ...) and order stretch ``r`` (scalar or broadcastable to (...), e.g. per
    point with a temperature field).  NaN where r <= 0 (an iterate far outside the load
    range), as the scalar version, so Newton fails and the step is cut back."""
    directors = np.asarray(directors, dtype=float)
    if directors.ndim == 0 or directors.shape[0] != 3:
        raise ValueError(f"directors must have shape (3, ...), got {directors.shape}")
    length = np.linalg.norm(directors, axis=0)
    if np.any(length == 0.0):
        raise ValueError("a director has zero length")
    n = directors / length
    shape = n.shape[1:]
    r = np.broadcast_to(np.asarray(r, dtype=float), shape)
    along = n[:, None] * n[None, :]
    across = np.eye(3).reshape((3, 3) + (1,) * len(shape)) - along
    with np.errstate(invalid="ignore", divide="ignore"):
        if convention == "multiplicative":
            rho = r / r_ref
            G = rho * along + rho**-0.5 * across
        elif convention == "additive":
            G = (np.eye(3).reshape((3, 3) + (1,) * len(shape)) + (r - r_ref) * along
                 + (r**-0.5 - r_ref**-0.5) * across)
        else:
            raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")
    return np.where(r > 0.0, G, np.nan)


class FieldLoad:
    """A region's eigen-stretch at its quadrature points: the curve and heating ramp of
    ``base`` with ``directors`` (3, ne, nq) and temperature ``weight`` (ne, nq) (None = 1).

    ``eigen_stretch_at(s)`` is (3, 3, ne, nq).  The local order stretch is the ramp's
    r(s) where w = 1 (exactly, so a uniform field equals ``base`` to round-off) and
    r(T_ref + w (T_ramp(s) - T_ref)) elsewhere: not linear in s, but smooth, because T_ramp(s)
    is (dT/dr -> 0 at T_NI) and a point with w < 1 stays below T_NI.  Temperatures, the load
    parameter of a temperature and every other attribute (T_reference, T_final, alpha, ...)
    are the base ramp's: reported temperatures are the w = 1 temperature.
    """

    def __init__(self, base: ThermalLoad, directors: np.ndarray,
                 weight: np.ndarray | None = None):
        directors = np.asarray(directors, dtype=float)
        if directors.ndim != 3 or directors.shape[0] != 3:
            raise ValueError(f"directors must have shape (3, ne, nq), got {directors.shape}")
        length = np.linalg.norm(directors, axis=0)
        if np.any(length == 0.0) or not np.all(np.isfinite(length)):
            raise ValueError("every director must be a finite non-zero vector")
        self.base = base
        self.directors = directors / length
        if weight is not None:
            weight = np.asarray(weight, dtype=float)
            if weight.shape != directors.shape[1:]:
                raise ValueError(f"weight must have shape {directors.shape[1:]}, "
                                 f"got {weight.shape}")
            if np.any(weight < 0.0) or np.any(weight > 1.0):
                raise ValueError("the temperature weight must lie in [0, 1]")
            if np.all(weight == 1.0):
                weight = None
        self.weight = weight

    def __getattr__(self, name: str):
        # only called for attributes not found on the instance: the base ramp's
        if name == "base":
            raise AttributeError(name)
        return getattr(self.base, name)

    @property
    def shape(self) -> tuple[int, int]:
        """(n_elements, n_points) of the region's quadrature points."""
        return self.directors.shape[1], self.directors.shape[2]

    def temperature_at(self, load_parameter: float) -> float:
        return self.base.temperature_at(load_parameter)

    def load_parameter_at(self, temperature: float) -> float:
        return self.base.load_parameter_at(temperature)

    def order_stretch_field(self, load_parameter: float) -> np.ndarray | float:
        """The local order stretch r at the points (a scalar for a uniform temperature)."""
        r_ramp = self.base.order_stretch_at(load_parameter)
        if self.weight is None:
            return r_ramp
        base = self.base
        T_ramp = base.temperature_at(load_parameter)
        local = order_stretch(base.T_reference + self.weight * (T_ramp - base.T_reference),
                              base.alpha, base.beta, base.T_NI)
        return np.where(self.weight == 1.0, r_ramp, local)

    def eigen_stretch_at(self, load_parameter: float) -> np.ndarray:
        return eigen_stretch_field(self.order_stretch_field(load_parameter),
                                   self.base.r_reference, self.directors, self.base.convention)


__all__ = [
    "FieldLoad",
    "axis_vector",
    "azimuthal",
    "constant_director",
    "eigen_stretch_field",
    "linear_weight",
    "point_data_weight",
    "radial",
    "splay_bend",
    "twisted_nematic",
]
