"""Result objects: one JSON converter and one verb, ``to_dict``, for every result type.

Results are frozen dataclasses deriving from :class:`Result`; ``to_dict()`` gives a plain,
JSON-ready dict (numpy arrays and scalars become lists and Python numbers, non-finite floats
become ``None``). Units are those of the fields (SI; the field docstrings name them).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import PurePath
from typing import Any

import numpy as np

__all__ = ["Result", "to_jsonable"]


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, tuples, paths, results and non-finite floats to JSON-ready values."""
    if isinstance(obj, Result):
        return obj.to_dict()
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        value = float(obj)
        return value if math.isfinite(value) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, PurePath):
        return str(obj)
    return obj


class Result:
    """Mixin for result dataclasses: ``to_dict()`` over the dataclass fields.

    A subclass that should leave bulky fields (particle positions, time series) out of its
    plain dict lists their names in ``_dict_exclude``.
    """

    _dict_exclude: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The result as a plain, JSON-ready dict (SI units, as the fields)."""
        if not dataclasses.is_dataclass(self):
            raise TypeError(f"{type(self).__name__} must be a dataclass to derive from Result")
        return {
            f.name: to_jsonable(getattr(self, f.name))
            for f in dataclasses.fields(self)
            if f.name not in self._dict_exclude and not f.name.startswith("_")
        }
