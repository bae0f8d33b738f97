"""Calibration targets: a measured quantity, its tolerance, and the mismatch of a simulated run."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import InputError

__all__ = ["Target", "make_targets", "mismatch"]


@dataclass(frozen=True)
class Target:
    """A measured quantity: simulator output ``name``, measured ``value``, ``tolerance`` (same unit)."""

    name: str
    value: float
    tolerance: float


_TARGET_RULES: dict[str, tuple[float, float, str]] = {
    # name: (exclusive lower, exclusive upper, unit)
    "repose_angle_deg": (0.0, 90.0, "deg"),
    "bulk_density_kg_m3": (0.0, 25000.0, "kg/m^3"),
}


def make_targets(
    targets: Mapping[str, float] | Sequence[Target], tolerances: Mapping[str, float] | None = None
) -> list[Target]:
    """Validated targets. Default tolerances: 0.5 deg for angles, 1 % of the value otherwise.

    A repose angle must lie strictly between 0 and 90 deg; a bulk density between 0 and
    25000 kg/m^3 (InputError otherwise).
    """
    tolerances = dict(tolerances or {})
    items = (
        [(t.name, t.value, t.tolerance) for t in targets]
        if not isinstance(targets, Mapping)
        else [(k, v, tolerances.get(k)) for k, v in targets.items()]
    )
    if not items:
        raise InputError(field="targets", value=[], allowed="at least one measured target")
    out = []
    for name, value, tol in items:
        v = float(value)
        rule = _TARGET_RULES.get(name)
        if rule is None and name.endswith("_angle_deg"):  # any other measured angle, e.g. pedestal_angle_deg
            rule = _TARGET_RULES["repose_angle_deg"]
        lo, hi, unit = rule or (-math.inf, math.inf, "")
        if not (math.isfinite(v) and lo < v < hi):
            raise InputError(
                field=name, value=value, allowed=f"must lie strictly between {lo:g} and {hi:g} {unit}"
            )
        if tol is None:
            tol = 0.5 if name.endswith("_deg") else 0.01 * abs(v)
        tol = float(tol)
        if not (tol > 0 and math.isfinite(tol)):
            raise InputError(field=f"tolerance of {name}", value=tol, allowed="must be > 0")
        out.append(Target(name, v, tol))
    return out




def mismatch(res: Mapping[str, Any], targets: Sequence[Target]) -> float:
    """Largest per-target |simulated - target| in units of the target's tolerance."""
    vals = []
    for t in targets:
        v = res.get(t.name)
        if v is None or not math.isfinite(float(v)):
            return math.nan
        vals.append(abs(float(v) - t.value) / t.tolerance)
    return max(vals)

