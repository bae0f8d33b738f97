"""The vehicle: masses, geometry, drive components, and its quasi-static axle loads.

Coordinates: x forward, z up, origin at the front-axle ground contact; the rear
axle is at x = -wheelbase. Distances "behind the front axle" are positive
rearward, "ahead of the front axle" positive forward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import yaml
from pydantic import ValidationInfo, field_validator

from ..config import ConfigModel, load_yaml, quantity, validate_mapping
from ..constants import GRAVITY
from ..errors import InputError
from .components import DieselEngine, Generator, Inverter, PumpMotor, Reducer, TractionMotor
from .tyre import Ground, Tyre

__all__ = [
    "GRAVITY",
    "Vehicle",
    "AxleLoads",
    "axle_loads",
    "load_vehicle",
    "load_ground",
    "ground_names",
    "bundled_vehicle_path",
]

_DATA = "drivetrain"
_BUNDLED = {"35t": "ewl_35t.yaml"}


class Vehicle(ConfigModel):
    """An electric wheel loader with four wheel motors (see docs/validation-drivetrain.md).

    Masses [kg]; lengths [m]; speeds [m/s]; accelerations [m/s^2]. ``sources`` maps every
    parameter path (e.g. ``"front_motor.peak_torque"``) to ``"source: ..."`` or
    ``"designed: ..."``. ``custom_grounds`` adds ground types (traction curve, rolling
    resistance, source) to the bundled ones; ``ground`` names the default.
    """

    name: str
    empty_mass: float = quantity(..., unit="kg", gt=0, le=1e6, description="operating mass without payload")
    rated_payload: float = quantity(..., unit="kg", gt=0, le=2e5, description="rated load in the bucket")
    wheelbase: float = quantity(..., unit="m", gt=0, le=20, description="front to rear axle")
    cog_behind_front_axle: float = quantity(..., unit="m", gt=0, le=20,
                                            description="empty machine centre of gravity")
    cog_height: float = quantity(..., unit="m", gt=0, le=10, description="empty machine centre of gravity")
    payload_ahead_of_front_axle: float = quantity(..., unit="m", gt=0, le=20,
                                                  description="payload centroid, carry position")
    payload_height: float = quantity(..., unit="m", gt=0, le=15,
                                     description="payload centroid, carry position")
    shovel_point_ahead_of_front_axle: float = quantity(..., unit="m", gt=0, le=20,
                                                       description="where the shovel force acts")
    shovel_point_height: float = quantity(..., unit="m", ge=0, le=5,
                                          description="where the shovel force acts")
    shovel_vertical_fraction: float = quantity(0.2, unit="1", ge=-1, le=1,
                                               description="downward / horizontal shovel-force component")
    bucket_width: float = quantity(..., unit="m", gt=0, le=20, description="bucket width B")
    bucket_depth: float = quantity(..., unit="m", gt=0, le=10, description="bucket depth L1")
    first_gear_speed: float = quantity(..., unit="m/s", gt=0, le=10, description="first-gear top speed")
    first_gear_acceleration: float = quantity(..., unit="m/s^2", gt=0, le=5,
                                              description="first-gear pick-up acceleration (VCU)")
    top_speed: float = quantity(..., unit="m/s", gt=0, le=30, description="required top speed")
    gradeability: float = quantity(..., unit="1", ge=0, le=1,
                                   description="required climbable grade tan(theta)")
    tyre: Tyre
    reducer: Reducer
    front_motor: TractionMotor
    rear_motor: TractionMotor
    inverter: Inverter
    generator: Generator
    engine: DieselEngine
    pump: PumpMotor
    custom_grounds: dict[str, Ground] = {}
    ground: str = "broken_rock"
    sources: dict[str, str] = {}

    # Cross-field checks as field validators (earlier fields are in ``info.data``), so that an
    # error names the field and its value instead of printing the whole vehicle.
    @field_validator("cog_behind_front_axle")
    @classmethod
    def _cog_between_axles(cls, a: float, info: ValidationInfo) -> float:
        L = info.data.get("wheelbase")
        if L is not None and a >= L:
            raise ValueError(f"puts the centre of gravity behind the rear axle (wheelbase {L:g} m); "
                             f"allowed (0, {L:g}) m")
        return a

    @field_validator("shovel_point_ahead_of_front_axle")
    @classmethod
    def _shovel_point_near_bucket(cls, x: float, info: ValidationInfo) -> float:
        d = info.data.get("payload_ahead_of_front_axle")
        if d is not None and x < 0.5 * d:
            raise ValueError(f"must lie near the bucket: >= half the payload distance, {0.5 * d:g} m")
        return x

    @field_validator("ground")
    @classmethod
    def _known_ground(cls, name: str, info: ValidationInfo) -> str:
        known = set(ground_names()) | set(info.data.get("custom_grounds") or {})
        if name not in known:
            raise ValueError(f"not one of {', '.join(sorted(known))}")
        return name

    @property
    def loaded_mass(self) -> float:
        """Empty mass + rated payload [kg]."""
        return self.empty_mass + self.rated_payload

    @property
    def wheel_radius(self) -> float:
        """Tyre rolling radius [m]."""
        return self.tyre.rolling_radius

    def motors(self) -> tuple[TractionMotor, TractionMotor, TractionMotor, TractionMotor]:
        """Motors in wheel order front-left, front-right, rear-left, rear-right."""
        return (self.front_motor, self.front_motor, self.rear_motor, self.rear_motor)

    def with_motors(self, front: TractionMotor, rear: TractionMotor, ratio: float | None = None) -> Vehicle:
        """A copy with other front/rear motors (and reduction ratio, if given)."""
        data = self.model_dump()
        data["front_motor"] = front.model_dump()
        data["rear_motor"] = rear.model_dump()
        if ratio is not None:
            data["reducer"]["ratio"] = float(ratio)
        return Vehicle.model_validate(data)

    def ground_model(self, name: str | None = None) -> Ground:
        """The ground ``name`` (default: the vehicle's): a custom one of this vehicle or a bundled one."""
        name = name or self.ground
        if name in self.custom_grounds:
            return self.custom_grounds[name]
        return load_ground(name)

    def genset_power(self) -> float:
        """Electrical power the generator set can put on the DC bus [W]."""
        return self.engine.max_power() * self.generator.efficiency


@dataclass(frozen=True)
class AxleLoads:
    """Normal loads [N] on the front and rear axle (both wheels together)."""

    front: float
    rear: float

    @property
    def total(self) -> float:
        """Sum of both axle loads [N]."""
        return self.front + self.rear

    @property
    def front_share(self) -> float:
        """front / (front + rear) [-]."""
        return self.front / self.total


def axle_loads(
    vehicle: Vehicle,
    payload: float = 0.0,
    acceleration: float = 0.0,
    shovel_horizontal: float = 0.0,
    shovel_vertical: float | None = None,
    grade: float = 0.0,
    payload_inertial: bool = True,
) -> AxleLoads:
    """Quasi-static axle normal loads [N] from moment balance about the two ground contacts.

    ``payload`` [kg] sits at the carry position; ``acceleration`` [m/s^2] is the forward
    acceleration (d'Alembert force -m a at each centre of gravity); ``shovel_horizontal``
    [N] is the insertion resistance (acting rearward on the bucket at the shovel point);
    ``shovel_vertical`` [N] its downward component (default: the vehicle's
    ``shovel_vertical_fraction`` times the horizontal force); ``grade`` [rad] uphill
    positive. ``payload_inertial=False`` counts the payload's weight but not its
    inertia (material being scooped, see the shovel scenario).

    Front load (moments about the rear contact, wheelbase L):
    N_f L = m_e g cos(th) (L - a) + m_p g cos(th) (L + d) + F_v (L + d_s)
            - (m_e h + m_p' h_p) (acc + g sin(th)) - F_h h_s,
    N_r = (m_e + m_p) g cos(th) + F_v - N_f.
    """
    if payload < 0:
        raise InputError(field="payload", value=payload, allowed="must be >= 0 kg")
    v = vehicle
    L = v.wheelbase
    Fv = v.shovel_vertical_fraction * shovel_horizontal if shovel_vertical is None else shovel_vertical
    g_n = GRAVITY * math.cos(grade)
    g_t = GRAVITY * math.sin(grade)
    m_in = payload if payload_inertial else 0.0
    # pitching moment of the d'Alembert and downhill weight components at the CoG heights
    pitch = (v.empty_mass * v.cog_height * (acceleration + g_t)
             + m_in * v.payload_height * (acceleration + g_t)
             + (0.0 if payload_inertial else payload * v.payload_height * g_t))
    front = (
        v.empty_mass * g_n * (L - v.cog_behind_front_axle)
        + payload * g_n * (L + v.payload_ahead_of_front_axle)
        + Fv * (L + v.shovel_point_ahead_of_front_axle)
        - pitch
        - shovel_horizontal * v.shovel_point_height
    ) / L
    rear = (v.empty_mass + payload) * g_n + Fv - front
    return AxleLoads(front=front, rear=rear)


def _data_dir() -> Path:
    return Path(str(resources.files("wheelloader") / "data" / _DATA))


def bundled_vehicle_path(name: str = "35t") -> Path:
    """Path of a bundled vehicle file (``"35t"``: the 35 t EWL of the paper)."""
    if name not in _BUNDLED:
        raise InputError(field="vehicle", value=name,
                         allowed=f"one of {sorted(_BUNDLED)} or a YAML file path")
    return _data_dir() / _BUNDLED[name]


def load_vehicle(name_or_path: str | Path = "35t") -> Vehicle:
    """Load a vehicle: a bundled name (``"35t"``) or a YAML file following :class:`Vehicle`."""
    text = str(name_or_path)
    path = bundled_vehicle_path(text) if text in _BUNDLED else Path(text)
    if text not in _BUNDLED and path.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(field="vehicle", value=text, allowed=f"one of {sorted(_BUNDLED)} or a .yaml file")
    return load_yaml(path, Vehicle)


def _grounds_raw() -> dict:
    return yaml.safe_load((_data_dir() / "grounds.yaml").read_text(encoding="utf-8"))


def ground_names() -> list[str]:
    """Names of the bundled ground types."""
    return sorted(_grounds_raw())


def load_ground(name: str) -> Ground:
    """A bundled ground type (``gravel``, ``broken_rock``, ``ore_pile``) with its cited traction curve."""
    raw = _grounds_raw()
    if name not in raw:
        raise InputError(field="ground", value=name, allowed=f"one of {', '.join(sorted(raw))}")
    return validate_mapping(Ground, raw[name], source=f"grounds.yaml[{name}]")
