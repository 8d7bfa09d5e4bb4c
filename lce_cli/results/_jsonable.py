"""Conversion of numerical-core values to strict JSON.

Why: the case dict, the summary and HDF5 attributes receive numpy scalars, arrays, paths and
non-finite floats from the numerical core; strict JSON (``allow_nan=False``) has no NaN, so a
result that did not converge is recorded as ``null`` and every JSON reader can load the file.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import PurePath
from typing import Any

import numpy as np


def to_jsonable(value: Any) -> Any:
    """Return ``value`` as plain JSON types: NaN/inf -> None, numpy -> Python, Path -> str."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if math.isfinite(number) else None
    if isinstance(value, np.ndarray):
        return [to_jsonable(item) for item in value.tolist()]
    if isinstance(value, Mapping):
        return {str(key): to_jsonable(item) for key, item in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [to_jsonable(item) for item in value]
    if isinstance(value, PurePath):
        return str(value)
    if hasattr(value, "model_dump"):  # a pydantic model passed where a dict was expected
        return to_jsonable(value.model_dump())
    if isinstance(value, complex):
        return to_jsonable([value.real, value.imag])
    raise TypeError(f"cannot store a value of type {type(value).__name__} as JSON: {value!r}")


def dumps(value: Any, **kwargs: Any) -> str:
    """Strict JSON text of ``value`` (after :func:`to_jsonable`)."""
    return json.dumps(to_jsonable(value), allow_nan=False, **kwargs)
