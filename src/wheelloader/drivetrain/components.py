"""Components of the diesel-electric distributed drive, each a small validated config model.

Power path (paper section 6): diesel engine -> generator -> rectifier / DC bus ->
four inverters -> four wheel motors -> four hub reducers -> wheels; a fifth motor
on the same bus drives the hydraulic pump of the working device.

All parameters are SI (W, N m, rad/s, kg m^2). Losses: motor copper loss ~ T^2,
iron/friction loss ~ |omega|, a constant loss; reducer and inverter as constant efficiencies applied in the
direction of the power flow; generator as a constant efficiency.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import ValidationInfo, field_validator

from ..config import ConfigModel, quantity
from ..constants import GRAVITY
from ..errors import InputError
from ..validation import check_range

__all__ = [
    "DieselEngine",
    "Generator",
    "Inverter",
    "TractionMotor",
    "Reducer",
    "PumpMotor",
    "RPM",
    "torque_envelope",
]

RPM = 2.0 * math.pi / 60.0
"""One revolution per minute in rad/s."""


class DieselEngine(ConfigModel):
    """Diesel engine of the generator set.

    ``torque_curve_rpm`` / ``torque_curve_Nm`` tabulate the full-load torque [N m]
    against crankshaft speed [rpm]; the set runs at the fixed ``operating_speed_rpm``
    (a genset governor), so the power available to the generator is
    T(n_op) * omega(n_op) [W].
    """

    torque_curve_rpm: list[float]
    torque_curve_Nm: list[float]
    operating_speed_rpm: float = quantity(1800.0, unit="rpm", gt=0, le=5000,
                                          description="governed genset speed")

    @field_validator("torque_curve_rpm")
    @classmethod
    def _speeds_increasing(cls, n: list[float]) -> list[float]:
        a = np.asarray(n, dtype=float)
        if a.size < 2 or not np.all(np.isfinite(a)) or np.any(np.diff(a) <= 0):
            raise ValueError("needs at least 2 finite, strictly increasing speeds [rpm]")
        return n

    @field_validator("torque_curve_Nm")
    @classmethod
    def _torques(cls, t: list[float], info: ValidationInfo) -> list[float]:
        a = np.asarray(t, dtype=float)
        n = info.data.get("torque_curve_rpm")
        if n is not None and a.size != len(n):
            raise ValueError(f"needs one torque per tabulated speed ({len(n)})")
        if np.any(a < 0) or not np.all(np.isfinite(a)):
            raise ValueError("torques must be finite and >= 0 N m")
        return t

    @field_validator("operating_speed_rpm")
    @classmethod
    def _inside_curve(cls, op: float, info: ValidationInfo) -> float:
        n = info.data.get("torque_curve_rpm")
        if n is not None and not (n[0] <= op <= n[-1]):
            raise ValueError(f"must lie inside the tabulated torque curve, [{n[0]:g}, {n[-1]:g}] rpm")
        return op

    def max_torque(self, speed_rpm: float) -> float:
        """Full-load torque [N m] at crankshaft speed ``speed_rpm`` [rpm] (linear, 0 outside the table)."""
        return float(np.interp(speed_rpm, self.torque_curve_rpm, self.torque_curve_Nm, left=0.0, right=0.0))

    def max_power(self, speed_rpm: float | None = None) -> float:
        """Full-load shaft power [W] at ``speed_rpm`` (default: the operating speed)."""
        n = self.operating_speed_rpm if speed_rpm is None else speed_rpm
        return self.max_torque(n) * n * RPM


class Generator(ConfigModel):
    """Generator + rectifier feeding the DC bus: P_bus = efficiency * P_shaft [W]."""

    efficiency: float = quantity(0.95, unit="1", gt=0, le=1, description="shaft-to-DC-bus efficiency")


class Inverter(ConfigModel):
    """Traction or pump inverter (DC bus <-> motor terminals) with a constant efficiency.

    Motoring: P_dc = P_ac / efficiency; generating: P_dc = P_ac * efficiency [W].
    """

    efficiency: float = quantity(0.97, unit="1", gt=0, le=1, description="DC-AC conversion efficiency")

    def dc_power(self, ac_power: np.ndarray | float) -> np.ndarray | float:
        """DC-side power [W] for AC-side (motor terminal) power ``ac_power`` [W]."""
        p = np.asarray(ac_power, dtype=float)
        out = np.where(p >= 0.0, p / self.efficiency, p * self.efficiency)
        return float(out) if out.ndim == 0 else out


class Reducer(ConfigModel):
    """Wheel-hub reducer: wheel torque [N m] = ratio * efficiency * motor torque when the motor
    drives, ratio / efficiency * motor torque when the wheel drives the motor (braking); ratio and
    efficiency dimensionless [-]."""

    ratio: float = quantity(..., unit="1", gt=1, le=500, description="motor speed / wheel speed")
    efficiency: float = quantity(0.95, unit="1", gt=0, le=1, description="mechanical efficiency")


def torque_envelope(speed: np.ndarray, peak_torque, rated_power, max_speed) -> np.ndarray:
    """|T|max [N m] at shaft speed [rad/s]: ``peak_torque`` [N m] up to the base speed,
    ``rated_power`` [W] / |omega| above it, fading linearly to 0 between ``max_speed`` [rad/s]
    and 1.05 ``max_speed``. Parameters may be arrays (one entry per motor)."""
    w = np.abs(speed)
    t = np.minimum(peak_torque, rated_power / np.maximum(w, 1e-12))
    fade = np.minimum(np.maximum((1.05 * max_speed - w) / (0.05 * max_speed), 0.0), 1.0)
    return t * fade


class TractionMotor(ConfigModel):
    """Wheel motor with a torque-speed envelope and a loss model.

    Envelope: |T| <= ``peak_torque`` up to the base speed omega_b = P/T_peak, then
    |T| <= ``rated_power`` / |omega| (constant power) up to ``max_speed``; above it the
    torque fades linearly to zero over 5 % of ``max_speed`` (keeps the model continuous).

    Losses [W] (copper ~ T^2, iron/friction ~ speed, a constant), expressed as
    fractions of the rated power so that re-rated motors keep the shape of their map:
    P_cu = f_cu P (T/T_peak)^2, P_fe = f_fe P |omega|/omega_max, P_0 = f_0 P.
    """

    peak_torque: float = quantity(..., unit="N m", gt=0, le=1e5, description="torque up to base speed")
    rated_power: float = quantity(..., unit="W", gt=0, le=1e7, description="constant-power limit")
    max_speed: float = quantity(..., unit="rad/s", gt=0, le=2000, description="maximum shaft speed")
    rotor_inertia: float = quantity(1.0, unit="kg m^2", ge=0, le=1000, description="rotor inertia")
    copper_loss_fraction: float = quantity(0.04, unit="1", ge=0, lt=0.5,
                                           description="copper loss at peak torque / rated power")
    speed_loss_fraction: float = quantity(0.02, unit="1", ge=0, lt=0.5,
                                          description="iron+friction loss at max speed / rated power")
    constant_loss_fraction: float = quantity(0.005, unit="1", ge=0, lt=0.5,
                                             description="speed- and torque-independent loss / rated power")

    @field_validator("max_speed")
    @classmethod
    def _above_base_speed(cls, w_max: float, info: ValidationInfo) -> float:
        t, p = info.data.get("peak_torque"), info.data.get("rated_power")
        if t is not None and p is not None and p / t >= w_max:
            raise ValueError(f"must be above the base speed rated_power/peak_torque = {p / t:.4g} rad/s")
        return w_max

    @property
    def base_speed(self) -> float:
        """Corner speed omega_b = rated_power / peak_torque [rad/s]."""
        return self.rated_power / self.peak_torque

    @property
    def copper_coefficient(self) -> float:
        """k_cu [W/(N m)^2] with P_cu = k_cu T^2."""
        return self.copper_loss_fraction * self.rated_power / self.peak_torque**2

    @property
    def speed_loss_coefficient(self) -> float:
        """k_fe [W/(rad/s)] with P_fe = k_fe |omega|."""
        return self.speed_loss_fraction * self.rated_power / self.max_speed

    @property
    def constant_loss(self) -> float:
        """P_0 [W]."""
        return self.constant_loss_fraction * self.rated_power

    def max_torque(self, speed: np.ndarray | float) -> np.ndarray | float:
        """Envelope |T|max [N m] at shaft speed ``speed`` [rad/s] (either sign)."""
        out = torque_envelope(np.asarray(speed, dtype=float), self.peak_torque, self.rated_power,
                              self.max_speed)
        return float(out) if out.ndim == 0 else out

    def losses(self, torque: np.ndarray | float, speed: np.ndarray | float) -> tuple:
        """(copper, iron/friction, constant) losses [W] at shaft torque [N m] and speed [rad/s]."""
        t = np.asarray(torque, dtype=float)
        w = np.asarray(speed, dtype=float)
        cu = self.copper_coefficient * t * t
        fe = self.speed_loss_coefficient * np.abs(w)
        c0 = np.full(np.broadcast(t, w).shape, self.constant_loss)
        return cu, fe, c0

    def electrical_power(self, torque: np.ndarray | float, speed: np.ndarray | float) -> np.ndarray | float:
        """Terminal power [W] = T omega + losses (motoring > 0, generating < 0 once |T omega| > losses)."""
        cu, fe, c0 = self.losses(torque, speed)
        out = np.asarray(torque) * np.asarray(speed) + cu + fe + c0
        return float(out) if np.ndim(out) == 0 else out

    def efficiency(self, torque: np.ndarray | float, speed: np.ndarray | float) -> np.ndarray | float:
        """Efficiency [-] in the direction of the power flow (mechanical/electrical when motoring,
        electrical/mechanical when generating); NaN where no power flows."""
        mech = np.asarray(torque, dtype=float) * np.asarray(speed, dtype=float)
        elec = np.asarray(self.electrical_power(torque, speed), dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            eta = np.where(mech > 0, mech / elec, np.where(mech < 0, elec / mech, np.nan))
        eta = np.where(np.isfinite(eta) & (eta > 0), eta, np.where(mech != 0, 0.0, np.nan))
        return float(eta) if eta.ndim == 0 else eta

    def efficiency_map(self, n_speed: int = 60,
                       n_torque: int = 50) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Motoring efficiency map inside the envelope: (speed [rad/s], torque [N m], eta [-] or NaN)."""
        w = np.linspace(self.max_speed / n_speed, self.max_speed, n_speed)
        t = np.linspace(self.peak_torque / n_torque, self.peak_torque, n_torque)
        W, T = np.meshgrid(w, t)
        eta = np.asarray(self.efficiency(T, W), dtype=float)
        eta[T > self.max_torque(W) + 1e-9] = np.nan
        return w, t, eta

    def scaled(self, peak_torque: float, rated_power: float) -> TractionMotor:
        """A copy re-rated to ``peak_torque`` [N m] and ``rated_power`` [W] (same loss fractions)."""
        data = self.model_dump()
        data.update(peak_torque=float(peak_torque), rated_power=float(rated_power))
        try:
            return TractionMotor(**data)
        except ValueError as exc:
            raise InputError(
                f"motor re-rating to {peak_torque:.4g} N m, {rated_power:.4g} W: {exc}") from None


class PumpMotor(ConfigModel):
    """Electric motor of the working-device pump (lift and tilt).

    Lift power for raising the payload plus the working-device mass by a height
    dh [m] in a time t [s]: P_el = (m_payload + m_device) g dh / (t eta_hyd eta_motor) [W],
    capped at ``rated_power``.
    """

    rated_power: float = quantity(..., unit="W", gt=0, le=1e7, description="pump motor rated power")
    motor_efficiency: float = quantity(0.94, unit="1", gt=0, le=1, description="pump motor efficiency")
    hydraulic_efficiency: float = quantity(0.75, unit="1", gt=0, le=1,
                                           description="pump + valves + cylinders efficiency")
    working_device_mass: float = quantity(..., unit="kg", ge=0, le=1e6,
                                          description="effective lifted mass of arms and bucket")

    def lift_power(self, payload: float, lift_height: float, duration: float, g: float = GRAVITY) -> float:
        """Electrical power [W] to lift ``payload`` [kg] + the device by ``lift_height`` [m] in
        ``duration`` [s]; raises InputError if it exceeds the pump motor rating."""
        check_range("duration", duration, gt=0, unit="s")
        check_range("payload", payload, ge=0, unit="kg")
        hydraulic = (payload + self.working_device_mass) * g * max(lift_height, 0.0) / duration
        p = hydraulic / (self.hydraulic_efficiency * self.motor_efficiency)
        if p > self.rated_power * (1 + 1e-9):
            raise InputError(
                field="lift duration", value=duration,
                allowed=f"needs {p / 1e3:.0f} kW of pump power, the pump motor is rated "
                        f"{self.rated_power / 1e3:.0f} kW: lengthen the lift",
            )
        return p
