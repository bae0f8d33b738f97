"""Bundled catalog of loader classes 3-35 t (YAML under ``wheelloader/data/bucket``).

Each file holds one :class:`~wheelloader.bucket.machine.MachineConfig`; its
``provenance`` maps every value (dotted field path) to ``source: ...`` (a public
figure, cited) or ``designed`` (chosen here so the machine meets the usual
kinematic criteria; see docs/validation-bucket.md).
"""

from __future__ import annotations

from functools import cache
from importlib.resources import files

from ..config import parse_yaml, validate_mapping
from ..errors import InputError
from .machine import Machine, MachineConfig

__all__ = ["catalog", "load_class", "CLASS_NAMES", "class_config"]

CLASS_NAMES = ("3t", "5t", "7t", "9t", "12t", "15t", "35t")
"""The bundled loader classes, named by rated load (t = 1000 kg)."""


def _data_dir():
    return files("wheelloader") / "data" / "bucket"


def class_config(name: str) -> MachineConfig:
    """Validated config of a bundled class (``"3t"`` ... ``"35t"``)."""
    if name not in CLASS_NAMES:
        raise InputError(field="class", value=name, allowed=f"one of {', '.join(CLASS_NAMES)}")
    res = _data_dir() / f"loader_{name}.yaml"
    data = parse_yaml(res.read_text(encoding="utf-8"), f"loader_{name}.yaml")
    return validate_mapping(MachineConfig, data, source=f"loader_{name}.yaml")


@cache
def _machine(name: str) -> Machine:
    return Machine(class_config(name))


def load_class(name: str) -> Machine:
    """The bundled machine of a class, e.g. ``load_class("5t")``, with ``.bucket`` and ``.linkage``."""
    return _machine(name)


def catalog() -> list[dict[str, object]]:
    """One row per bundled class: name, rated load [kg], operating weight [kg], spec capacity
    [m^3], bucket width B [m] and depth L1 [m], wheelbase [m], tyre, description."""
    rows = []
    for name in CLASS_NAMES:
        cfg = class_config(name)
        v = cfg.vehicle
        rows.append({"class": name, "description": cfg.description, "rated_load_kg": v.rated_load,
                     "operating_weight_kg": v.operating_weight, "spec_capacity_m3": v.spec_capacity,
                     "inner_width_m": cfg.bucket.inner_width, "bucket_depth_L1_m": cfg.bucket.floor_length,
                     "wheelbase_m": v.wheelbase, "tyre_size": v.tyre_size,
                     "tyre_rolling_radius_m": v.tyre_rolling_radius})
    return rows
