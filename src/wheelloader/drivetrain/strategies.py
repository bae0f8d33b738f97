"""Torque distribution strategies of the vehicle control unit (VCU).

A strategy turns the total wheel-torque demand [N m] of the driver controller into
four wheel-torque demands (order: front-left, front-right, rear-left, rear-right),
each then clipped to its motor envelope. What a strategy may use is what a real
VCU measures: the normal-load estimate from payload weighing and a filtered
accelerometer, wheel slips from wheel-speed sensors, and the motor envelopes.

``equal``         25 % per wheel.
``fixed``         a fixed front-axle share of the total.
``load``          wheel torque proportional to the estimated normal load (equal use of
                  adhesion on all wheels: the axle-load-proportional split).
``slip-control``  equal split plus a per-wheel traction control: a wheel whose slip
                  exceeds ``target_slip`` has its torque reduced linearly to zero over
                  ``slip_band``; the torque removed is given to wheels with slip below
                  the target, in proportion to their envelope headroom.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..validation import check_range

__all__ = ["Strategy", "StrategyContext", "make_strategy", "STRATEGY_NAMES"]

STRATEGY_NAMES = ("equal", "fixed", "load", "slip-control")
"""The torque-split strategies: equal shares, a fixed front share, load-proportional, slip control."""


@dataclass
class StrategyContext:
    """What the VCU knows when it splits torque (arrays of 4, wheel order fl, fr, rl, rr).

    ``normal_load_estimate`` [N], ``slip`` [-], ``wheel_torque_limit`` [N m] (motor envelope
    seen at the wheel, >= 0).
    """

    normal_load_estimate: np.ndarray
    slip: np.ndarray
    wheel_torque_limit: np.ndarray


@dataclass(frozen=True)
class Strategy:
    """A torque split: ``name`` in STRATEGY_NAMES; ``front_share`` [-] for ``fixed``;
    ``target_slip`` and ``slip_band`` [-] for ``slip-control``."""

    name: str = "load"
    front_share: float = 0.5
    target_slip: float = 0.15
    slip_band: float = 0.10
    label: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if self.name not in STRATEGY_NAMES:
            raise InputError(field="strategy", value=self.name, allowed=f"one of {', '.join(STRATEGY_NAMES)}")
        check_range("front_share", self.front_share, ge=0.0, le=1.0)
        check_range("target_slip", self.target_slip, gt=0.0, lt=1.0)
        check_range("slip_band", self.slip_band, gt=0.0, lt=1.0)

    @property
    def display_name(self) -> str:
        """Name for tables and plots: the label if given, else the strategy (with its share)."""
        if self.label:
            return self.label
        if self.name == "fixed":
            return f"fixed {self.front_share:.0%} front"
        return self.name

    def shares(self, ctx: StrategyContext) -> np.ndarray:
        """Base share of each wheel [-] (sums to 1)."""
        if self.name == "fixed":
            f = self.front_share / 2.0
            return np.array([f, f, 0.5 - f, 0.5 - f])
        if self.name == "load":
            n = np.maximum(ctx.normal_load_estimate, 0.0)
            total = float(n.sum())
            return n / total if total > 0 else np.full(4, 0.25)
        return np.full(4, 0.25)

    def allocate(self, total_torque: float, ctx: StrategyContext) -> np.ndarray:
        """Wheel-torque demands [N m] for a total demand ``total_torque`` [N m], within the envelopes."""
        lim = ctx.wheel_torque_limit
        demand = total_torque * self.shares(ctx)
        if self.name == "slip-control" and total_torque > 0.0:
            # proportional slip limiter per wheel: 1 below the target, 0 at target + band
            s = np.maximum(ctx.slip, 0.0)
            keep = np.clip(1.0 - (s - self.target_slip) / self.slip_band, 0.0, 1.0)
            wanted = np.minimum(demand, lim)
            limited = wanted * keep
            removed = float((wanted - limited).sum())
            # wheels well below the target take the removed torque (smooth weight, no switching)
            grip = np.clip((self.target_slip - s) / (0.5 * self.slip_band), 0.0, 1.0)
            headroom = np.maximum(lim - limited, 0.0) * grip
            room = float(headroom.sum())
            if removed > 0.0 and room > 0.0:
                limited = limited + headroom * min(removed / room, 1.0)
            return limited
        return np.clip(demand, -lim, lim)


def make_strategy(name: str, front_share: float = 0.5, target_slip: float = 0.15) -> Strategy:
    """A :class:`Strategy` by CLI name (``equal``, ``fixed``, ``load``, ``slip-control``), with
    the front torque share [-] for ``fixed`` and the target slip [-] for ``slip-control``."""
    return Strategy(name=name, front_share=front_share, target_slip=target_slip)
