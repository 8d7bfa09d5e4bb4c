"""The design value that reaches a goal: ``lce target CASE --vary KEY --range A,B --goal
NAME=VALUE`` (docs/fit.md).

Why a bracketed root find (Brent) and nothing cleverer: a case quantity as a function of one
key is a black box that costs one ``lce run`` per value, is usually monotonic over a design
range but not smooth to the solver's tolerance (meshes, step control), and may be undefined
(no first contact below ``temperature.final``).  Brent's method only needs a sign change, never
leaves its bracket and is superlinear where the function is smooth; the bracket it ends with is
a guaranteed enclosure of the root, reported as the interval.  Each evaluation is a full run in
its own folder ``OUT/eval_<i>_<key>=<value>/``, so every point can be inspected or replotted.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lce_cli.fit import FitError, FitResult, _run


class TargetError(FitError):
    """Bad input to ``target`` (key, range, goal) or a goal the range does not bracket."""


def split_goal(goal: str) -> tuple[str, str]:
    """``"T_first_contact=75"`` -> ``("T_first_contact", "75")``."""
    name, sep, value = goal.partition("=")
    if not sep or not name.strip() or not value.strip():
        raise TargetError(f"--goal {goal!r}: expected NAME=VALUE, e.g. T_first_contact=75")
    return name.strip(), value.strip()


def _resolved(case: Any, key: str) -> Any:
    """The value of the dotted ``key`` in the resolved case dict (SI floats)."""
    node: Any = case.model_dump()
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise TargetError(f"--vary {key}: not a key of this {case.scene} case")
        node = node[part]
    return node


def key_value(case_source: Any, overrides: Sequence[str], key: str, value: Any) -> float:
    """``value`` (a number or a string with a unit, as in a case file) of ``key`` in SI, as
    the case schema converts it: the same rules and messages as ``--set``."""
    from lce_cli.config import CaseError, load_case

    try:
        case = load_case(case_source, list(overrides) + [f"{key}={value}"])
    except CaseError as error:
        raise TargetError(f"--vary {key}: {error}") from None
    resolved = _resolved(case, key)
    if isinstance(resolved, bool) or not isinstance(resolved, (int, float)):
        raise TargetError(f"--vary {key}: its value {resolved!r} is not a number; target "
                          "varies one numeric key")
    return float(resolved)


def goal_value(text: str | float, unit: str, name: str) -> float:
    """The goal in the quantity's summary unit: a bare number is taken in that unit, a
    string with a unit (``1 kPa``, ``348 K``) is converted to it."""
    try:
        return float(text)
    except (TypeError, ValueError):
        pass
    from lce_cli.config.units import ureg

    try:
        quantity = ureg.Quantity(str(text))
        converted = quantity.to(_pint_unit(unit))
    except Exception:  # pint raises several unrelated types
        raise TargetError(f"--goal {name}={text}: not a number or a quantity in the unit "
                          f"of {name} ({unit})") from None
    return float(converted.magnitude)


def _pint_unit(unit: str) -> str:
    return {"1": "dimensionless", "": "dimensionless"}.get(unit, unit)


def target(case: str | Path | dict, vary: str, range_: Sequence[Any], goal: str, *,
           out: str | Path | None = None, overrides: Sequence[str] | None = None,
           xtol: float | None = None, rtol: float = 1e-6, max_iterations: int = 30,
           plot: bool = True, quiet: bool = True) -> FitResult:
    """The value of ``vary`` in ``range_`` = (low, high) at which summary quantity NAME of
    ``goal`` (``"NAME=VALUE"``) equals VALUE.

    Both ends are run first; if NAME - VALUE has the same sign at both (or NAME is missing,
    null or not finite at one), :class:`TargetError` names the two end values.  Then Brent's
    method (``scipy.optimize.brentq``) to ``xtol`` on the key (default 1e-4 of the range,
    converted to SI like the range ends) or ``rtol``.  The returned ``parameters[vary]`` has
    the root as ``value`` and the final sign-change bracket among the evaluations as
    ``interval`` (a sure enclosure, not a statistical interval).  A run that fails
    numerically raises its ``SolverError`` (the runs so far stay in OUT)."""
    from scipy.optimize import brentq

    from lce_cli.config import load_case

    overrides = list(overrides or [])
    name, goal_text = split_goal(goal)
    if len(range_) != 2:
        raise TargetError(f"--range: expected two values LOW,HIGH, got {len(range_)}")
    base = load_case(case, overrides)  # CaseError: names the file and key
    if vary.startswith("scene"):
        raise TargetError(f"--vary {vary}: the scene is not a numeric key")
    _resolved(base, vary)  # an unknown key fails here, before any run
    low, high = (key_value(case, overrides, vary, v) for v in range_)
    if low == high:
        raise TargetError(f"--range: both ends are {low} (SI); give two different values")
    if xtol is None:
        xtol = 1e-4 * abs(high - low)
    out_dir = Path(out) if out is not None else None
    started = time.perf_counter()
    evaluations: list[dict[str, Any]] = []
    state: dict[str, Any] = {}
    cache: dict[float, float] = {}  # brentq evaluates the ends again: run each value once

    def quantity(x: float) -> float:
        if x in cache:
            return cache[x]
        folder = None
        if out_dir is not None:
            folder = out_dir / f"eval_{len(evaluations)}_{vary}={x:.6g}"
        summary = _run(case, folder, overrides + [f"{vary}={x!r}"], plots=False, quiet=quiet)
        quantities = summary.get("quantities") or {}
        if name not in quantities:
            raise TargetError(f"--goal {name}: not a quantity of this {base.scene} case; it "
                              f"has {', '.join(sorted(quantities))}")
        value = quantities[name]
        if "goal" not in state:
            state["unit"] = (summary.get("units") or {}).get(name, "")
            state["goal"] = goal_value(goal_text, state["unit"], name)
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) \
            and math.isfinite(value)
        evaluations.append({"value": x, "quantity": float(value) if ok else None,
                            "residual": float(value) - state["goal"] if ok else None,
                            "status": summary.get("status"),
                            "folder": str(folder) if folder is not None else None})
        cache[x] = float(value) - state["goal"] if ok else math.nan
        return cache[x]

    f_low, f_high = quantity(low), quantity(high)
    unit = state["unit"]
    if not (math.isfinite(f_low) and math.isfinite(f_high)) or f_low * f_high > 0:
        ends = ", ".join(f"{vary}={row['value']:.6g}: {name}="
                         f"{'none' if row['quantity'] is None else format(row['quantity'], '.6g')}"
                         for row in evaluations)
        raise TargetError(f"--goal {name}={state['goal']:.6g} {unit}: not bracketed by "
                          f"--range ({ends}); widen the range or change the goal")
    if f_low == 0 or f_high == 0:
        root, iterations = (low if f_low == 0 else high), 0
    else:
        def finite(x: float) -> float:
            value = quantity(x)
            if not math.isfinite(value):
                raise TargetError(f"--goal {name}: undefined (none) at {vary}={x:.6g} inside "
                                  "the range; narrow the range")
            return value

        root, info = brentq(finite, low, high, xtol=xtol, rtol=max(rtol, 4.5e-16),
                            maxiter=max_iterations, full_output=True, disp=False)
        iterations = int(info.iterations)
        if not info.converged:
            raise TargetError(f"--goal {name}: Brent did not converge in {max_iterations} "
                              f"iterations ({info.flag})")
    # the tightest bracket among the evaluations
    done = [row for row in evaluations if row["residual"] is not None]
    negative = [r["value"] for r in done if r["residual"] <= 0]
    positive = [r["value"] for r in done if r["residual"] >= 0]
    pairs = [(a, b) for a in negative for b in positive]
    a, b = min(pairs, key=lambda pair: abs(pair[0] - pair[1]))
    bracket = sorted((a, b))
    key_unit = _unit_of(base, vary)
    parameters = {vary: {"value": float(root), "interval": [float(bracket[0]),
                                                            float(bracket[1])],
                         "unit": key_unit}}
    record = {
        "command": "target",
        "case": str(case) if not isinstance(case, dict) else "dict",
        "overrides": overrides,
        "vary": vary,
        "key_unit": key_unit,
        "range": [low, high],
        "goal": {"name": name, "value": state["goal"], "unit": unit, "given": goal_text},
        "parameters": parameters,
        "interval_method": "the final bracket: the two closest evaluated values of the key "
                           "with the goal residual of opposite signs (encloses the root)",
        "method": "scipy.optimize.brentq on the summary quantity minus the goal",
        "xtol": xtol,
        "rtol": rtol,
        "iterations": iterations,
        "evaluations": evaluations,
        "seconds": time.perf_counter() - started,
    }
    result = FitResult(parameters, record)
    if out_dir is not None:
        from lce_cli import __version__

        out_dir.mkdir(parents=True, exist_ok=True)
        result.out = out_dir
        record["version"] = __version__
        if plot:
            from lce_cli.post.fit import target_figure

            result.plots = [target_figure(record, out_dir)]
        record["plots"] = [str(p) for p in result.plots]
        (out_dir / "target.json").write_text(json.dumps(record, indent=1, allow_nan=False)
                                             + "\n", encoding="utf-8")
    return result


def _unit_of(case: Any, key: str) -> str:
    """The SI unit of a case key, from its schema field (``m``, ``Pa``, ``degC``, ``1``)."""
    from lce_cli.config.units import quantity_kind

    model: Any = type(case)
    field = None
    for part in key.split("."):
        fields = getattr(model, "model_fields", None)
        if not fields or part not in fields:
            return ""
        field = fields[part]
        model = field.annotation
    if field is None:
        return ""
    kind = quantity_kind(list(field.metadata))
    if kind is not None:
        return kind.si_unit
    if key.startswith("temperature.") or key.endswith("T_NI"):
        return "degC"
    return "1"
