"""Material parameters from measurements: eq. 1 from strip lengths, a film's modulus from its
wrinkle wavelength (``lce fit curve``, ``lce fit film``; docs/fit.md).

Why these routes:

* ``fit_curve`` fits eq. 1 (:func:`lce_cli.material.thermo.order_stretch`, the same function
  the finite-element model uses, so a fitted set means the same thing in ``lce run``) by
  nonlinear least squares in the *measured* variable (the stretch along the director, or
  across it, r^(-1/2)), so the residual and its intervals are in the units of the data.
* ``fit_film`` inverts the finite-element wrinkling cell itself (not eq. 4, which as printed
  is 1.44x off, and whose corrected form still ignores the finite substrate and the film's
  bonded face), starting from the finite-depth closed form, and reports how far that closed
  form is from the FE answer.

Both write ``OUT/fit.json`` (every parameter's ``value`` and 95 % ``interval`` in SI units /
degC, as summary.json) and a figure.  Bad input raises :class:`FitError` (one line naming the
file and line, or the option), which the CLI turns into exit status 2.
"""

from __future__ import annotations

import csv
import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

PARAMETERS = ("alpha", "beta", "T_NI")
UNITS = {"alpha": "1", "beta": "1", "T_NI": "degC", "film.E": "Pa"}
NEMATIC_FRACTION = 0.1  # a point is nematic if r - 1 exceeds this share of the largest r - 1
CONFIDENCE = 0.95


class FitError(ValueError):
    """Bad input to a fit (file, column, line, option): one user-facing line."""


@dataclass
class FitResult:
    """What a fit found: ``parameters[name] = {"value", "interval", "unit", ...}``, the whole
    ``fit.json`` document as ``record`` and the files written."""

    parameters: dict[str, dict[str, Any]]
    record: dict[str, Any]
    out: Path | None = None
    plots: list[Path] = field(default_factory=list)

    def value(self, name: str) -> float:
        return float(self.parameters[name]["value"])

    def interval(self, name: str) -> tuple[float, float]:
        low, high = self.parameters[name]["interval"]
        return float(low), float(high)


# ----------------------------------------------------------------------------- the data
def read_curve_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(temperature in degC, stretch) from a CSV file with a header naming the columns
    ``temperature`` and ``stretch`` (case-insensitive; other columns ignored; a unit after the
    name, ``temperature [degC]``, is allowed; ``#`` lines are comments).  A file without a
    header is read as two columns, temperature then stretch.

    Refuses, naming the file and the line, what a spreadsheet export gets wrong: missing
    columns, short rows, non-numeric or non-finite values."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as error:
        raise FitError(f"{path}: cannot read the data file ({error.strerror or error})") from None
    rows = [(number, row) for number, row in enumerate(csv.reader(text.splitlines()), start=1)
            if row and any(cell.strip() for cell in row) and not row[0].lstrip().startswith("#")]
    if not rows:
        raise FitError(f"{path}: no data (expected columns temperature, stretch)")
    first_line, header = rows[0]
    names = [cell.strip().lower().split("[")[0].split("(")[0].strip() for cell in header]
    if all(_is_number(cell) for cell in header):  # no header: temperature, stretch
        columns, data = (0, 1), rows
        if len(header) < 2:
            raise FitError(f"{path}: line {first_line}: expected two columns (temperature, "
                           f"stretch), found {len(header)}")
    else:
        missing = [name for name in ("temperature", "stretch") if name not in names]
        if missing:
            raise FitError(f"{path}: line {first_line}: missing column "
                           f"{' and '.join(repr(m) for m in missing)} (the header names "
                           f"{', '.join(repr(n) for n in names)}; expected temperature, stretch)")
        columns, data = (names.index("temperature"), names.index("stretch")), rows[1:]
    temperature, stretch = [], []
    for number, row in data:
        values = []
        for column, name in zip(columns, ("temperature", "stretch"), strict=True):
            if column >= len(row) or not row[column].strip():
                raise FitError(f"{path}: line {number}: no {name} value")
            cell = row[column].strip()
            if not _is_number(cell) or not math.isfinite(float(cell)):
                raise FitError(f"{path}: line {number}: {name} {cell!r} is not a finite number")
            values.append(float(cell))
        temperature.append(values[0])
        stretch.append(values[1])
    return np.asarray(temperature), np.asarray(stretch)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# ----------------------------------------------------------------------------- fit curve
def _model(temperature: np.ndarray, params: Sequence[float], across: bool) -> np.ndarray:
    from lce_cli.material.thermo import order_stretch

    r = order_stretch(temperature, *params)
    return r**-0.5 if across else r


def _t_quantile(dof: int) -> float:
    from scipy.stats import t

    return float(t.ppf(0.5 + CONFIDENCE / 2, dof))


def fit_curve(data: str | Path | tuple[Sequence[float], Sequence[float]], *,
              out: str | Path | None = None, across: bool = False,
              guess: dict[str, float] | None = None, plot: bool = True,
              label: str | None = None) -> FitResult:
    """Fit eq. 1, r = 1 + beta (1 - T/T_NI)^alpha (r = 1 above T_NI), to measured stretches.

    ``data``: a CSV path (:func:`read_curve_csv`) or ``(temperature_degC, stretch)`` arrays;
    ``across``: the stretch is measured across the director (r^(-1/2)).  Bounded nonlinear
    least squares (``scipy.optimize.least_squares``, trust region reflective) with alpha,
    beta > 0 and T_NI bounded below by the highest nematic point (stretch - 1 above
    ``NEMATIC_FRACTION`` of its largest value: eq. 1 is exactly 1 above T_NI, so a T_NI below
    a point that is clearly stretched is impossible, and the bound keeps the fit off the flat
    branch where the residual does not depend on alpha and beta).  95 % intervals from the
    covariance s^2 (J^T J)^-1 at the optimum with Student's t on n - 3 degrees of freedom
    (linearised: they are honest where the fit is well determined, i.e. with points on both
    sides of T_NI and several in the steep part below it)."""
    from scipy.optimize import least_squares

    source = str(data) if isinstance(data, (str, Path)) else (label or "arrays")
    if isinstance(data, (str, Path)):
        temperature, measured = read_curve_csv(data)
    else:
        temperature, measured = (np.asarray(v, dtype=float) for v in data)
        if temperature.shape != measured.shape or temperature.ndim != 1:
            raise FitError(f"{source}: temperature and stretch must be 1D arrays of one length")
        if not (np.all(np.isfinite(temperature)) and np.all(np.isfinite(measured))):
            raise FitError(f"{source}: temperature and stretch must be finite numbers")
    n = temperature.size
    if n <= len(PARAMETERS):
        raise FitError(f"{source}: {n} data points; eq. 1 has {len(PARAMETERS)} parameters "
                       f"(alpha, beta, T_NI): give at least {len(PARAMETERS) + 1}")
    if np.any(measured <= 0):
        bad = int(np.flatnonzero(measured <= 0)[0])
        raise FitError(f"{source}: point {bad + 1}: stretch {measured[bad]} is not positive")
    order = measured**-2.0 if across else measured  # r, the stretch along the director
    excess = order - 1.0
    if excess.max() <= 0:
        raise FitError(f"{source}: no point is stretched along the director (r > 1"
                       f"{', i.e. stretch across < 1' if across else ''}): nothing to fit; "
                       f"use --across if the stretch is measured across the director")
    nematic = excess > NEMATIC_FRACTION * excess.max()
    t_low = float(temperature[nematic].max())
    above = temperature[temperature > t_low]
    t_high = float(above.min()) if above.size else t_low + max(1.0, 0.02 * abs(t_low))
    if t_low <= 0:
        raise FitError(f"{source}: the highest nematic point is at {t_low} degC; eq. 1 needs "
                       "T/T_NI in degC with T_NI > 0")
    # starting guess: T_NI between the last nematic and first isotropic point; alpha, beta
    # from a straight line through log(r - 1) against log(1 - T/T_NI)
    T0 = 0.5 * (t_low + t_high)
    use = nematic & (temperature < T0)
    if (guess or {}).keys() - set(PARAMETERS):
        raise FitError(f"guess: unknown parameter(s) {sorted(set(guess) - set(PARAMETERS))}")
    try:
        slope, intercept = np.polyfit(np.log(1 - temperature[use] / T0), np.log(excess[use]), 1)
        alpha0, beta0 = float(np.clip(slope, 0.02, 5.0)), float(np.exp(intercept))
    except (ValueError, np.linalg.LinAlgError, TypeError):
        alpha0, beta0 = 0.3, float(excess.max())
    start = {"alpha": alpha0, "beta": beta0, "T_NI": T0, **(guess or {})}
    start["T_NI"] = max(start["T_NI"], t_low * (1 + 1e-9))
    evaluations: list[dict[str, float]] = []

    def residual(p: np.ndarray) -> np.ndarray:
        res = _model(temperature, p, across) - measured
        evaluations.append({"alpha": float(p[0]), "beta": float(p[1]), "T_NI": float(p[2]),
                            "sum_of_squares": float(res @ res)})
        return res

    started = time.perf_counter()
    lower = [1e-6, 1e-9, t_low]
    upper = [10.0, np.inf, np.inf]
    x0 = np.clip([start[name] for name in PARAMETERS], lower, [10.0, 1e12, 1e12])
    x0[2] = max(x0[2], t_low * (1 + 1e-9))
    solution = least_squares(residual, x0, bounds=(lower, upper), method="trf",
                             x_scale="jac", xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=2000)
    p = solution.x
    res = solution.fun
    dof = n - len(PARAMETERS)
    ssr = float(res @ res)
    s2 = ssr / dof
    J = solution.jac
    with np.errstate(all="ignore"):
        covariance = s2 * np.linalg.pinv(J.T @ J)
    sigma = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    t_value = _t_quantile(dof)
    parameters = {}
    for i, name in enumerate(PARAMETERS):
        parameters[name] = {"value": float(p[i]),
                            "interval": [float(p[i] - t_value * sigma[i]),
                                         float(p[i] + t_value * sigma[i])],
                            "standard_error": float(sigma[i]), "unit": UNITS[name]}
    on_bound = bool(abs(p[2] - t_low) <= 1e-9 * max(1.0, abs(t_low)))
    notes = []
    if on_bound:
        notes.append(f"T_NI is on its lower bound, the highest nematic point {t_low} degC: "
                     "the data do not resolve T_NI better than their spacing there")
    with np.errstate(all="ignore"):
        scale = np.sqrt(np.outer(np.diag(covariance), np.diag(covariance)))
        correlation = np.where(scale > 0, covariance / np.where(scale > 0, scale, 1), 0.0)
    record = {
        "command": "fit curve",
        "data": {"source": source, "points": int(n),
                 "stretch": "across the director (r^(-1/2))" if across else
                            "along the director (r)",
                 "temperature": temperature.tolist(), "measured": measured.tolist()},
        "model": "eq. 1: r = 1 + beta (1 - T/T_NI)^alpha below T_NI, 1 above (T in degC)",
        "parameters": parameters,
        "confidence": CONFIDENCE,
        "interval_method": f"covariance s^2 (J^T J)^-1 at the optimum, Student t({dof}) "
                           f"= {t_value:.4g}",
        "covariance": covariance.tolist(),
        "correlation": correlation.tolist(),
        "residual": {"sum_of_squares": ssr, "rms": math.sqrt(ssr / n),
                     "standard_deviation": math.sqrt(s2), "degrees_of_freedom": dof,
                     "max_abs": float(np.max(np.abs(res)))},
        "bounds": {"T_NI": [t_low, None], "alpha": [lower[0], upper[0]], "beta": [lower[1], None]},
        "starting_guess": start,
        "iterations": int(solution.nfev),
        "jacobian_evaluations": int(solution.njev or 0),
        "optimizer": {"method": "scipy.optimize.least_squares (trf)", "status":
                      int(solution.status), "message": str(solution.message)},
        "evaluations": evaluations,
        "notes": notes,
        "seconds": time.perf_counter() - started,
        "units": dict(UNITS),
    }
    result = FitResult(parameters, record)
    if out is not None:
        _finish(result, Path(out), plot, "curve", across=across)
    return result


def curve_band(result: FitResult, temperature: np.ndarray, across: bool = False
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(curve, low, high): the fitted curve and its 95 % confidence band (delta method with
    the fit's covariance and t quantile) on ``temperature``."""
    p = np.array([result.value(name) for name in PARAMETERS])
    covariance = np.asarray(result.record["covariance"])
    curve = _model(temperature, p, across)
    gradient = np.empty((temperature.size, 3))
    for i in range(3):
        step = 1e-6 * max(abs(p[i]), 1e-6)
        up, down = p.copy(), p.copy()
        up[i] += step
        down[i] -= step
        if i == 2:
            down[i] = max(down[i], p[i])  # one-sided at a bound-like kink
        gradient[:, i] = (_model(temperature, up, across) - _model(temperature, down, across)) \
            / (up[i] - down[i])
    spread = np.sqrt(np.clip(np.einsum("ij,jk,ik->i", gradient, covariance, gradient), 0, None))
    t_value = _t_quantile(result.record["residual"]["degrees_of_freedom"])
    return curve, curve - t_value * spread, curve + t_value * spread


# ----------------------------------------------------------------------------- fit film
def _parse_length(value: str | float, option: str) -> float:
    from lce_cli.config.units import LENGTH, parse_quantity

    try:
        number = parse_quantity(value, LENGTH)
    except Exception as error:  # PydanticCustomError: its message is one line
        text = error.message() if callable(getattr(error, "message", None)) else str(error)
        raise FitError(f"{option}: {text}") from None
    return float(number)


def _closed_form_modulus(wavelength: float, case: Any, route: str) -> float:
    """film.E whose analytic wavelength is ``wavelength``: ``half_space`` (eq. 4 with its
    factor 3, inverted exactly) or a finite-depth route (no_slip, bonded; Brent on log E)."""
    from scipy.optimize import brentq

    from lce_cli.theory import wrinkling_theory as theory

    h, E_s, nu_f = case.film.thickness, case.lce.E, case.film.nu
    E_hs = theory.film_modulus_from_wavelength(wavelength, h, nu_f, E_s)
    if route == "half_space":
        return E_hs
    H = case.substrate.ratio * h

    def gap(log_e: float) -> float:
        return math.log(theory.finite_depth_critical_strain(h, H, math.exp(log_e), nu_f, E_s,
                                                            route)[1] / wavelength)

    x = math.log(E_hs)
    low, high = x - 0.5, x + 0.5
    for _ in range(20):  # widen until bracketed (a very shallow substrate shifts the answer)
        if gap(low) < 0 < gap(high):
            break
        low, high = low - 0.5, high + 0.5
    return math.exp(brentq(gap, low, high, xtol=1e-12))


FILM_REFINEMENT = 2  # the cell mesh the inversion uses unless --set mesh.refinement says


def fit_film(case: str | Path | dict, wavelength: str | float, *,
             uncertainty: str | float | None = None, out: str | Path | None = None,
             overrides: Sequence[str] | None = None, configuration: str = "reference",
             rtol: float = 1e-4, max_iterations: int = 8, step: float = 0.1,
             plot: bool = True, quiet: bool = True, route: str = "bonded") -> FitResult:
    """film.E from a measured wrinkle wavelength, by inverting the FE wrinkling cell.

    The FE wavelength (summary ``wavelength``) is measured in the **reference**
    configuration: it is the width of the periodic cell in the mesh, drawn flat and stress
    free at ``temperature.reference``.  The deformed wavelength is that width times the
    substrate's in-plane stretch 1 - eps: at the onset ``wavelength (1 - strain_critical)``,
    at the final temperature ``wavelength (1 - film_strain_final)`` (the cell is periodic in
    the material, so the wavelength stays the cell's width); the scene reports only the
    reference one, and both deformed ones are computed here from the film strains it
    reports.  ``configuration='deformed'`` says the measurement was taken at
    ``temperature.final`` on the wrinkled film: it is divided by 1 - film_strain_final (which
    depends on the substrate only, not on film.E) before the inversion.

    The iteration is a secant on log E against log lambda (lambda ~ E^(1/3)), from the
    finite-depth closed form (``route``), until the FE wavelength is within ``rtol`` of the
    target.  The interval is from the measurement uncertainty (one standard deviation) by the
    local derivative: E +- 1.96 |dE/dlambda| u, dE/dlambda from two more FE runs at
    E (1 +- ``step``) (the secant's last points are too close for a derivative: the FE
    wavelength search's tolerance would dominate it).  Every run is a folder
    ``OUT/eval_<i>_film.E=<value>``."""
    from lce_cli.config import load_case

    overrides = list(overrides or [])
    target_measured = _parse_length(wavelength, "--wavelength")
    if not target_measured > 0:
        raise FitError(f"--wavelength: {wavelength!r} must be positive")
    u = 0.0 if uncertainty is None else _parse_length(uncertainty, "--uncertainty")
    if u < 0:
        raise FitError(f"--uncertainty: {uncertainty!r} must not be negative")
    if configuration not in ("reference", "deformed"):
        raise FitError(f"--configuration: {configuration!r}; allowed: reference, deformed")
    base = load_case(case, overrides)  # CaseError names the file and key
    if base.scene == "wrinkling" and base.mesh.refinement < FILM_REFINEMENT and not any(
            o.split("=", 1)[0].strip() == "mesh.refinement" for o in overrides):
        # E ~ lambda^3 triples the cell's wavelength error: refinement 1 (0.1 % in lambda)
        # misses the 1 % agreement with the finite-depth route, refinement 2 meets it
        overrides = [f"mesh.refinement={FILM_REFINEMENT}", *overrides]
        base = load_case(case, overrides)
    if base.scene != "wrinkling":
        raise FitError(f"{case}: scene {base.scene!r}; fit film needs a wrinkling case "
                       "(e.g. cases/wrinkling.yaml)")
    out_dir = Path(out) if out is not None else None
    started = time.perf_counter()
    evaluations: list[dict[str, Any]] = []

    def evaluate(E: float, tag: str) -> dict[str, Any]:
        folder = None
        if out_dir is not None:
            folder = out_dir / f"eval_{len(evaluations)}_film.E={E:.6g}"
        summary = _run(case, folder, overrides + [f"film.E={E!r}"], plots=False, quiet=quiet)
        q = summary["quantities"]
        row = {"film.E": E, "wavelength": q["wavelength"],
               "strain_critical": q["strain_critical"],
               "film_strain_final": q.get("film_strain_final"),
               "status": summary.get("status"), "role": tag,
               "folder": str(folder) if folder is not None else None}
        evaluations.append(row)
        return row

    # the starting guess from the closed forms, at the reference-configuration wavelength
    # (the deformed one needs the film strain at temperature.final: one run at the guess)
    guesses = {r: _closed_form_modulus(target_measured, base, r)
               for r in ("half_space", "no_slip", "bonded")}
    x = math.log(guesses[route])
    first = evaluate(math.exp(x), "iteration")
    scale = 1.0
    if configuration == "deformed":
        scale = 1.0 / (1.0 - float(first["film_strain_final"]))
    target_ref = target_measured * scale
    if configuration == "deformed":  # redo the guess at the reference wavelength
        guesses = {r: _closed_form_modulus(target_ref, base, r)
                   for r in ("half_space", "no_slip", "bonded")}
    y_target = math.log(target_ref)
    points = [(x, math.log(first["wavelength"]))]
    slope = 1.0 / 3.0  # d log lambda / d log E of the closed forms
    converged = abs(points[-1][1] - y_target) < rtol
    if configuration == "deformed" and not converged:  # the guess moved with the target
        x = math.log(guesses[route])
        row = evaluate(math.exp(x), "iteration")
        points.append((x, math.log(row["wavelength"])))
        converged = abs(points[-1][1] - y_target) < rtol
    while not converged and len(points) < max_iterations:
        if len(points) >= 2 and abs(points[-1][0] - points[-2][0]) > 1e-3:
            secant = (points[-1][1] - points[-2][1]) / (points[-1][0] - points[-2][0])
            slope = float(np.clip(secant, 0.2, 0.5))  # the FE lambda is resolved to ~0.2 %
        x = points[-1][0] + (y_target - points[-1][1]) / slope
        row = evaluate(math.exp(x), "iteration")
        points.append((x, math.log(row["wavelength"])))
        converged = abs(points[-1][1] - y_target) < rtol
    best = min(range(len(points)), key=lambda i: abs(points[i][1] - y_target))
    x_best, y_best = points[best]
    # interpolate to the target on the final slope (the last step's residual, < rtol)
    E = math.exp(x_best + (y_target - y_best) / slope)
    fitted_row = evaluations[best]
    # the local derivative: central difference in log space
    low = evaluate(math.exp(x_best) * (1 - step), "derivative")
    high = evaluate(math.exp(x_best) * (1 + step), "derivative")
    dlog = (math.log(high["wavelength"]) - math.log(low["wavelength"])) / \
        (math.log(1 + step) - math.log(1 - step))
    dE_dlambda = E / (target_ref * dlog)  # dE/dlambda_ref
    u_ref = u * scale
    half = 1.959963984540054 * abs(dE_dlambda) * u_ref
    closed = {r: {"film.E": g, "relative_difference": g / E - 1.0} for r, g in guesses.items()}
    eps_c = float(fitted_row["strain_critical"])
    h = base.film.thickness
    holds = bool(eps_c < 0.05 and h / target_ref < 0.05)
    agreement = abs(guesses["bonded"] / E - 1.0)
    wavelength_fe = float(fitted_row["wavelength"])
    eps_final = fitted_row["film_strain_final"]
    notes = [f"the interval is E +- 1.96 |dE/dlambda| u from the measurement uncertainty u "
             f"= {u:.4g} m alone (dE/dlambda by central difference of the FE model at E (1 +- "
             f"{step:g})); the FE model's own discretisation error (mesh.refinement "
             f"{base.mesh.refinement}; ~0.1 % in lambda at refinement 1) is not in it"]
    if not converged:
        notes.append(f"the FE wavelength did not come within {rtol:g} of the target in "
                     f"{max_iterations} runs; the value is interpolated on the last slope")
    if holds and agreement > 0.01:
        notes.append(f"the finite-depth bonded route differs from the FE inversion by "
                     f"{100 * agreement:.2f} % (more than 1 %)")
    parameters = {"film.E": {"value": E, "interval": [E - half, E + half],
                             "standard_error": abs(dE_dlambda) * u_ref, "unit": "Pa"}}
    record = {
        "command": "fit film",
        "case": str(case) if not isinstance(case, dict) else "dict",
        "overrides": overrides,
        "measurement": {"wavelength": target_measured, "uncertainty": u,
                        "configuration": configuration, "unit": "m",
                        "wavelength_reference": target_ref},
        "parameters": parameters,
        "confidence": CONFIDENCE,
        "interval_method": "measurement uncertainty (one standard deviation) times the local "
                           "derivative dE/dlambda of the FE model, times 1.96",
        "wavelength": {
            "configuration_of_scene": "reference (the periodic cell's width in the flat, "
                                      "stress-free mesh at temperature.reference)",
            "reference": wavelength_fe,
            "deformed_onset": wavelength_fe * (1.0 - eps_c),
            "deformed_final": (wavelength_fe * (1.0 - float(eps_final))
                               if eps_final is not None else None),
            "temperature_reference": base.temperature.reference,
            "temperature_final": base.temperature.final,
            "note": "deformed = reference x (1 - film strain): at the onset with "
                    "strain_critical, at temperature.final with film_strain_final (computed "
                    "here; the scene reports the reference one)"},
        "strain_critical": eps_c,
        "derivative": {"dlog_lambda_dlog_E": dlog, "dE_dlambda": dE_dlambda,
                       "unit": "Pa/m", "at": [low["film.E"], high["film.E"]]},
        "closed_form": closed,
        "agreement": {"route": "finite_depth bonded (lce_cli.theory.wrinkling_theory)",
                      "relative_difference": agreement, "limit": 0.01,
                      "route_holds": holds, "ok": bool(agreement <= 0.01 or not holds),
                      "holds_when": "strain_critical < 5 % and h / lambda < 5 %"},
        "starting_guess": {"route": route, "film.E": guesses[route]},
        "iterations": len(points),
        "converged": bool(converged),
        "rtol": rtol,
        "evaluations": evaluations,
        "notes": notes,
        "seconds": time.perf_counter() - started,
        "units": {"film.E": "Pa", "wavelength": "m"},
    }
    result = FitResult(parameters, record)
    if out_dir is not None:
        _finish(result, out_dir, plot, "film")
    return result


def _run(case: str | Path | dict, folder: Path | None, overrides: list[str], *, plots: bool,
         quiet: bool) -> dict[str, Any]:
    """One ``lce run`` (plots and XDMF off unless asked): its summary.  Without a folder the
    run goes to a scratch directory that is removed."""
    import tempfile

    from lce_cli.pipeline import run_case

    extra = [] if plots else ["output.plots=false", "output.xdmf=false"]
    warnings: list[str] = []
    if folder is None:
        with tempfile.TemporaryDirectory(prefix="lce_fit_") as scratch:
            return run_case(case, out=scratch, overrides=overrides + extra, quiet=quiet,
                            on_warning=warnings.append)
    return run_case(case, out=folder, overrides=overrides + extra, quiet=quiet,
                    on_warning=warnings.append)


def _finish(result: FitResult, out: Path, plot: bool, kind: str, **kwargs: Any) -> None:
    """Write OUT/fit.json and the figure (its path recorded in fit.json)."""
    from lce_cli import __version__

    out.mkdir(parents=True, exist_ok=True)
    result.out = out
    result.record["version"] = __version__
    if plot:
        from lce_cli.post import fit as post

        if kind == "curve":
            result.plots = [post.curve_figure(result, out, band=curve_band, **kwargs)]
        else:
            result.plots = [post.film_figure(result, out, **kwargs)]
    result.record["plots"] = [str(p) for p in result.plots]
    (out / "fit.json").write_text(json.dumps(result.record, indent=1, allow_nan=False) + "\n",
                                  encoding="utf-8")
