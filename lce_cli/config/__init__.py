"""Case configuration: schema, units, scene defaults, loading and templates.

``load_case`` turns a YAML file or dict (plus ``--set`` overrides) into a validated ``Case`` with
SI floats and °C temperatures; ``CaseError`` is the only exception it raises; ``case_template``
prints an annotated case for a scene. See docs/internals.md for the contract.
"""

from lce_cli.config.errors import CaseError
from lce_cli.config.loader import deep_merge, load_case, parse_overrides
from lce_cli.config.schema import CASE_CLASSES, SCENES, Case
from lce_cli.config.template import case_template
from lce_cli.config.units import parse_quantity, registry

__all__ = [
    "CASE_CLASSES",
    "SCENES",
    "Case",
    "CaseError",
    "case_template",
    "deep_merge",
    "load_case",
    "parse_overrides",
    "parse_quantity",
    "registry",
    "ureg",
]


def __getattr__(name: str):
    if name == "ureg":  # pint's registry, built on first use (lce_cli.config.units)
        return registry()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
