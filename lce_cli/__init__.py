"""lce: finite-element buckling, wrinkling and contact of constrained liquid crystal elastomers."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__version__ = "0.1.0"


def run_case(case, out=None, overrides=None, quiet=True):
    """Run one case (a path to YAML or a dict) end to end; see :func:`lce_cli.pipeline.run_case`."""
    from lce_cli.pipeline import run_case as _run_case

    return _run_case(case, out=out, overrides=overrides, quiet=quiet)


def fit_curve(data: Any, **kwargs: Any) -> Any:
    """Fit eq. 1 (alpha, beta, T_NI) to measured stretches; see :func:`lce_cli.fit.fit_curve`."""
    from lce_cli.fit import fit_curve as _fit_curve

    return _fit_curve(data, **kwargs)


def fit_film(case: Any, wavelength: str | float, **kwargs: Any) -> Any:
    """film.E from a wrinkle wavelength by the FE cell; see :func:`lce_cli.fit.fit_film`."""
    from lce_cli.fit import fit_film as _fit_film

    return _fit_film(case, wavelength, **kwargs)


def target(case: Any, vary: str, range_: Sequence[Any], goal: str, **kwargs: Any) -> Any:
    """The key value at which a quantity reaches a goal; see :func:`lce_cli.targeting.target`."""
    from lce_cli.targeting import target as _target

    return _target(case, vary, range_, goal, **kwargs)


__all__ = ["__version__", "fit_curve", "fit_film", "run_case", "target"]
