"""A run's own invariants: each check is a named value against a limit, and the run's status
follows from them (``ok`` only if every check holds, else ``warning`` with one reason per
failed check).  summary.json carries ``checks: {name: {ok, value, limit, message}}``.

Why a run checks itself: a scene can reach ``T_final`` on a wrong branch (a buckled beam that
stayed straight, a symmetry the input broke) without any solver failing, and only a
comparison against what the physics demands (the buckled amplitude exceeds the imperfection,
the penetration is a small part of the gap) tells."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class Check:
    name: str
    ok: bool
    value: float | str | None
    limit: float | str | None
    message: str

    def as_dict(self) -> dict:
        value = self.value
        if isinstance(value, float) and not math.isfinite(value):
            value = None
        return {"ok": bool(self.ok), "value": value, "limit": self.limit,
                "message": self.message}


@dataclass
class Checks:
    """The checks of one run, in the order they were made."""

    items: dict[str, Check] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def add(self, name: str, ok: bool, value=None, limit=None, message: str = "") -> bool:
        self.items[name] = Check(name, bool(ok), value, limit, message)
        return bool(ok)

    def at_most(self, name: str, value: float, limit: float, message: str) -> bool:
        """``value <= limit`` (a NaN value fails)."""
        return self.add(name, bool(value <= limit), float(value), float(limit), message)

    def at_least(self, name: str, value: float, limit: float, message: str) -> bool:
        return self.add(name, bool(value >= limit), float(value), float(limit), message)

    def note(self, text: str) -> None:
        if text not in self.notes:
            self.notes.append(text)

    @property
    def failed(self) -> list[Check]:
        return [c for c in self.items.values() if not c.ok]

    @property
    def status(self) -> str:
        return "ok" if not self.failed else "warning"

    def reasons(self) -> list[str]:
        return [f"{c.name}: {c.message} (value {_fmt(c.value)}, limit {_fmt(c.limit)})"
                for c in self.failed]

    def summary_extra(self) -> dict:
        """The entries a scene puts in summary.json's top level."""
        return {"status": self.status, "checks": {n: c.as_dict() for n, c in self.items.items()},
                "notes": list(self.notes), "reasons": self.reasons()}


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def postbuckling_checks(checks: Checks, *, T_reached: float, T_final: float,
                        switch: dict | None, T_critical: float, max_amplitude: float,
                        imperfection: float, branch: int, most_unstable: int | None) -> None:
    """The invariants of a path through a bifurcation: it reached T_final; the step past
    T_critical landed on a stable buckled branch; past T_critical + 0.5 K the amplitude
    exceeds ten imperfections (the structure did not stay near-straight); the followed
    branch kept zero negative directions (else a secondary bifurcation, reported)."""
    checks.at_least("reached_final_temperature", T_reached, T_final - 1e-6,
                    "the path must reach temperature.final")
    if switch is not None:
        checks.add("branch_switch", switch["ok"], switch.get("amplitude"), None,
                   "the step past T_critical must land on a stable buckled branch: "
                   + "; ".join(switch["attempts"]))
        if T_reached >= T_critical + 0.5:
            checks.at_least("buckled_amplitude", max_amplitude / max(imperfection, 1e-300),
                            10.0, "past T_critical + 0.5 K the buckled amplitude must exceed"
                            " 10x the imperfection (the structure must not stay straight)")
        amplitude = switch.get("amplitude")
        if amplitude is not None and amplitude * branch < 0:
            checks.note(f"the stable buckled branch lies on the side opposite to analysis.branch"
                        f" = {branch:+d}: the step toward it landed on an unstable state (see"
                        " checks.branch_switch)")
    if most_unstable is None:
        checks.note("the followed branch's stability was not checked (no LDL^T inertia"
                    " available for this size)")
    else:
        checks.at_most("followed_branch_stable", float(most_unstable), 0.0,
                       "negative directions of the followed branch's tangent (a secondary"
                       " bifurcation: see T_secondary)")
