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
from typing import Any

from pydantic import Field, ValidationError, ValidationInfo, field_validator, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from ..config import ConfigModel, load_yaml, quantity, read_yaml, validate_mapping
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
    "machine_figures",
    "MACHINE_FIELDS",
]

_DATA = "drivetrain"
_BUNDLED = {"35t": "ewl_35t.yaml"}


MACHINE_FIELDS = (
    "empty_mass", "rated_payload", "wheelbase", "cog_behind_front_axle", "cog_height",
    "payload_ahead_of_front_axle", "payload_height", "shovel_point_ahead_of_front_axle",
    "shovel_point_height", "bucket_width", "bucket_depth", "tyre.rolling_radius",
)
"""Vehicle fields that a loader class of the bucket catalog defines (see :func:`machine_figures`)."""

SHOVEL_POINT_HEIGHT_FRACTION = 1.0 / 3.0
"""Height of the insertion resistance's resultant above the bucket floor, as a fraction of the
bucket's back-wall height: a passive wedge's pressure grows with depth, so its resultant lies
at a third of the face height (Rankine's passive pressure, as in the wedge of McKyes & Ali
1977)."""


def machine_figures(machine: Any) -> dict[str, tuple[float, str]]:
    """The vehicle fields (:data:`MACHINE_FIELDS`) of loader class ``machine`` (a
    :class:`~wheelloader.bucket.Machine`), each with how it follows from the class:

    masses from the class's operating weight and rated load [kg]; wheelbase, empty centre of
    gravity and tyre rolling radius [m] as the class gives them; the payload at the heaped
    load's centroid in the carry pose (hinge pin at the carry height, bucket racked back); the
    shovel point at mid-floor of the bucket in the dig pose (where the material's weight and
    the floor reaction act, F2 + F3 of the paper's section 4) and at
    :data:`SHOVEL_POINT_HEIGHT_FRACTION` of the back-wall height; bucket width B and depth L1.
    """
    v = machine.vehicle
    name = machine.name
    payload = machine.carry_payload_point
    edge = machine.dig_cutting_edge
    design = machine.config.bucket
    prov = machine.config.provenance

    def given(path: str) -> str:
        return f"{prov.get(path, 'designed')} (bucket catalog, class {name}: {path})"

    def derived(how: str) -> str:
        return f"designed: {how} (bucket catalog, class {name})"

    return {
        "empty_mass": (float(v.operating_weight), given("vehicle.operating_weight")),
        "rated_payload": (float(v.rated_load), given("vehicle.rated_load")),
        "wheelbase": (float(v.wheelbase), given("vehicle.wheelbase")),
        "cog_behind_front_axle": (float(-v.cg[0]), given("vehicle.cg")),
        "cog_height": (float(v.cg[1]), given("vehicle.cg")),
        "payload_ahead_of_front_axle": (float(payload[0]), derived("heaped-load centroid in the carry pose")),
        "payload_height": (float(payload[1]), derived("heaped-load centroid in the carry pose")),
        "shovel_point_ahead_of_front_axle": (
            float(edge[0] - 0.5 * design.floor_length),
            derived(f"mid-floor of the bucket in the dig pose, cutting edge {edge[0]:.3f} m - L1/2")),
        "shovel_point_height": (
            float(max(edge[1], 0.0) + SHOVEL_POINT_HEIGHT_FRACTION * design.back_wall_height),
            derived("a third of the back-wall height above the floor, the passive wedge's resultant")),
        "bucket_width": (float(design.inner_width), given("bucket.inner_width")),
        "bucket_depth": (float(design.floor_length), given("bucket.floor_length")),
        "tyre.rolling_radius": (float(v.tyre_rolling_radius), given("vehicle.tyre_rolling_radius")),
    }


def _refuse(loc: tuple[str, ...], value: Any, message: str) -> None:
    """A validation error located at ``loc`` (so the one-line message names the field)."""
    error = PydanticCustomError("machine", message.replace("{", "{{").replace("}", "}}"))
    raise ValidationError.from_exception_data(
        "Vehicle", [InitErrorDetails(type=error, loc=loc, input=value)])


def _with_machine(data: dict, figures: dict[str, tuple[float, str]], name: str) -> dict:
    """``data`` with the class's figures filled in; a figure given with another value is refused."""
    data = dict(data)
    data["tyre"] = dict(data.get("tyre") or {})
    sources = dict(data.get("sources") or {})
    for path, (value, how) in figures.items():
        head, _, leaf = path.rpartition(".")
        where = data[head] if head else data
        key = leaf
        if key in where and where[key] is not None:
            try:
                ok = math.isclose(float(where[key]), value, rel_tol=1e-9, abs_tol=1e-12)
            except (TypeError, ValueError):
                ok = False
            if not ok:
                _refuse(tuple(path.split(".")), where[key],
                        f"contradicts machine {name!r}, which defines it as {value:.6g}; leave it out")
        where[key] = value
        sources.setdefault(path, how)
    sources.setdefault("machine", f"designed: the bucket catalog's {name} class gives masses and geometry")
    data["sources"] = sources
    return data


class Vehicle(ConfigModel):
    """An electric wheel loader with four wheel motors (see docs/validation-drivetrain.md).

    Masses [kg]; lengths [m]; speeds [m/s]; accelerations [m/s^2]. ``sources`` maps every
    parameter path (e.g. ``"front_motor.peak_torque"``) to ``"source: ..."`` or
    ``"designed: ..."``. ``custom_grounds`` adds ground types (traction curve, rolling
    resistance, source) to the bundled ones; ``ground`` names the default.

    ``machine`` names a loader class of the bucket catalog (``wheelloader.bucket``): the class
    then defines the masses and the geometry (:data:`MACHINE_FIELDS`, :func:`machine_figures`),
    so the shoveling simulation and the drivetrain see one machine; a file that gives one of
    those fields with another value is refused. Without ``machine`` every field is given.
    """

    name: str
    machine: str | None = Field(None, description="loader class of the bucket catalog that "
                                                  "defines masses and geometry (e.g. '35t')")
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

    @model_validator(mode="before")
    @classmethod
    def _fill_from_machine(cls, data: Any) -> Any:
        if not isinstance(data, dict) or data.get("machine") is None:
            return data
        from ..bucket.catalog import CLASS_NAMES, load_class

        name = data["machine"]
        if name not in CLASS_NAMES:
            _refuse(("machine",), name,
                    f"not a loader class of the catalog; allowed: {', '.join(CLASS_NAMES)}")
        return _with_machine(data, machine_figures(load_class(name)), name)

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
    return read_yaml(_data_dir() / "grounds.yaml")


def ground_names() -> list[str]:
    """Names of the bundled ground types."""
    return sorted(_grounds_raw())


def load_ground(name: str) -> Ground:
    """A bundled ground type (``gravel``, ``broken_rock``, ``ore_pile``) with its cited traction curve."""
    raw = _grounds_raw()
    if name not in raw:
        raise InputError(field="ground", value=name, allowed=f"one of {', '.join(sorted(raw))}")
    return validate_mapping(Ground, raw[name], source=f"grounds.yaml[{name}]")
