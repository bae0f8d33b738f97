"""A loader machine: vehicle figures, bucket and Z-bar linkage, and its ISO/SAE ratings.

Machine frame as in :mod:`wheelloader.bucket.linkage`: origin on the ground below the
front-axle centre, x forward, z up (SI units throughout).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import AfterValidator, Field, field_validator

from ..config import ConfigModel, load_yaml, quantity
from ..errors import InputError
from .geometry import Bucket, BucketDesign, BucketSummary
from .linkage import GRAVITY, LinkageDesign, Pose, ZBarLinkage

__all__ = ["VehicleSpec", "MachineConfig", "Machine", "MachineSummary", "load_machine", "BREAKOUT_OFFSET"]

BREAKOUT_OFFSET = 0.100  # m behind the cutting-edge tip (SAE J732, ISO 14397-2)


class VehicleSpec(ConfigModel):
    """Vehicle figures of one loader class (SI)."""

    rated_load: float = quantity(unit="kg", gt=0, le=1e5, description="rated operating load")
    operating_weight: float = quantity(unit="kg", gt=0, le=1e6, description="operating mass")
    spec_capacity: float = quantity(unit="m^3", gt=0, le=100, description="rated (heaped) bucket capacity")
    wheelbase: float = quantity(unit="m", gt=0, le=20, description="wheelbase")
    tyre_size: str = Field(description="tyre designation, e.g. 23.5R25")
    tyre_rolling_radius: float = quantity(unit="m", gt=0, le=5, description="loaded rolling radius")
    cg: tuple[float, float] = Field(description="centre of gravity (x, z) [m] of the empty machine")
    carry_hinge_height: float = quantity(unit="m", gt=0, le=10, description="hinge-pin height when carrying")
    breakout_rating: float | None = quantity(None, unit="N", gt=0, le=1e7,
                                             description="published breakout force")
    dump_clearance_rating: float | None = quantity(None, unit="m", gt=0, le=20,
                                                   description="published dump clearance at 45 deg")

    @field_validator("cg")
    @classmethod
    def _cg_finite(cls, cg: tuple[float, float]) -> tuple[float, float]:
        if not all(math.isfinite(c) for c in cg) or cg[1] <= 0:
            raise ValueError("needs finite (x, z) with z > 0 m")
        return cg

    @property
    def front_axle(self) -> np.ndarray:
        """Front-axle centre (x, z) [m] in the machine frame."""
        return np.array([0.0, self.tyre_rolling_radius])

    @property
    def rear_axle(self) -> np.ndarray:
        """Rear-axle centre (x, z) [m] in the machine frame."""
        return np.array([-self.wheelbase, self.tyre_rolling_radius])


def _provenance_word(text: str) -> str:
    if not (text == "designed" or text.startswith(("designed:", "source:"))):
        raise ValueError("must be 'designed', 'designed: <how>' or 'source: <citation>'")
    return text


class MachineConfig(ConfigModel):
    """One loader: name, vehicle, bucket design, linkage and the provenance of each value."""

    name: str
    description: str = ""
    vehicle: VehicleSpec
    bucket: BucketDesign
    linkage: LinkageDesign
    provenance: dict[str, Annotated[str, AfterValidator(_provenance_word)]] = Field(
        default_factory=dict, description="field path -> 'source: ...', 'designed' or 'designed: <how>'")


@dataclass(frozen=True)
class MachineSummary(BucketSummary):
    """Everything ``wheelloader bucket show --json`` prints (SI, angles in degrees as named).

    The bucket's figures (:class:`BucketSummary`), the rated capacity [m^3] and depth L1 [m],
    the ratings of :meth:`Machine.ratings` (ISO 14397-2, SAE J732) and the vehicle figures
    (masses [kg], wheelbase and axle/CG positions (x, z) in the machine frame [m], ratings given
    by the manufacturer [N], [m], None where not given). ``to_dict()`` names ``class_name``
    ``class``, as the JSON output always has.
    """

    class_name: str
    description: str
    spec_capacity_m3: float
    bucket_depth_L1_m: float
    hinge_pin_height_max_m: float
    dump_clearance_m: float
    dump_reach_m: float
    dump_angle_max_deg: float
    tilt_back_ground_deg: float
    tilt_back_carry_deg: float
    level_lift_deviation_deg: float
    dig_floor_height_m: float
    dig_bucket_angle_deg: float
    breakout_force_tilt_N: float
    breakout_force_lift_N: float
    tipping_limited_breakout_N: float
    lift_capacity_N: float
    rated_load_kg: float
    operating_weight_kg: float
    wheelbase_m: float
    tyre_size: str
    tyre_rolling_radius_m: float
    front_axle_xz_m: tuple[float, float]
    rear_axle_xz_m: tuple[float, float]
    cg_xz_m: tuple[float, float]
    breakout_rating_N: float | None
    dump_clearance_rating_m: float | None
    lift_stroke_max_m: float
    tilt_stroke_max_m: float

    def to_dict(self) -> dict[str, object]:
        """The summary as a plain, JSON-ready dict (``class`` first, then the bucket's figures)."""
        data = super().to_dict()
        return {"class": data.pop("class_name"), "description": data.pop("description"), **data}


class Machine:
    """A loader class ready to use: ``.vehicle``, ``.bucket`` (:class:`Bucket`), ``.linkage``.

    Ratings follow SAE J732 / ISO 14397-2 where they apply (see :meth:`ratings`).
    """

    def __init__(self, config: MachineConfig) -> None:
        self.config = config
        self.name = config.name
        self.vehicle = v = config.vehicle
        if not -v.wheelbase < v.cg[0] < 0.0:
            raise InputError(field="vehicle.cg", value=list(v.cg),
                             allowed=f"x must lie between the axles, in (-{v.wheelbase:g}, 0) m "
                                     "(origin below the front axle)")
        self.bucket = Bucket(config.bucket)
        self.linkage = ZBarLinkage(config.linkage, bucket_mass=self.bucket.shell_mass,
                                   bucket_cg=tuple(self.bucket.shell_cg))
        try:
            self.carry_lift_stroke  # noqa: B018 (checked here so a bad value fails at load time)
        except InputError as exc:
            raise InputError(field="vehicle.carry_hinge_height", value=self.vehicle.carry_hinge_height,
                             allowed=f"a hinge-pin height the boom reaches ({exc})") from None

    # convenience figures the empirical shovel-force model needs (paper Eq. 1-2)
    @property
    def bucket_width(self) -> float:
        """Bucket inner width B [m]."""
        return self.config.bucket.inner_width

    @property
    def bucket_depth(self) -> float:
        """Bucket depth L1 [m]: floor length from the cutting edge to the back wall."""
        return self.config.bucket.floor_length

    # ----- standard poses ------------------------------------------------------------------
    @cached_property
    def dig_strokes(self) -> tuple[float, float]:
        """(lift, tilt) strokes [m]: boom fully lowered, bucket floor level."""
        return 0.0, self.linkage.tilt_stroke_for_angle(0.0, 0.0)

    @cached_property
    def carry_lift_stroke(self) -> float:
        """Lift stroke [m] of the carry position (hinge pin at ``carry_hinge_height``)."""
        return self.linkage.lift_stroke_for_hinge_height(self.vehicle.carry_hinge_height)

    @cached_property
    def carry_payload_point(self) -> np.ndarray:
        """(x, z) [m] of the heaped load's centroid in the carry position (hinge pin at
        ``carry_hinge_height``, bucket racked fully back), machine frame."""
        pose = self.linkage.solve(self.carry_lift_stroke, self._carry_rackback_stroke())
        return np.asarray(pose.bucket_point(self.bucket.load_centroid), float)

    @cached_property
    def dig_cutting_edge(self) -> np.ndarray:
        """(x, z) [m] of the cutting-edge tip in the dig pose (boom lowest, floor level)."""
        return np.asarray(self.linkage.solve(*self.dig_strokes).bucket_point(self.bucket.cutting_edge), float)

    def floor_height(self, pose: Pose) -> float:
        """Height [m] of the lowest point of the outer floor (cutting-edge bottom) above ground."""
        b = self.bucket
        tip = b.cutting_edge
        heel = np.array([tip[0] - self.config.bucket.floor_length, b.outer_floor_z])
        front = np.array([tip[0], b.outer_floor_z])
        return float(min(pose.bucket_point(heel)[1], pose.bucket_point(front)[1]))

    def _theta_range(self, lift_stroke: float, n: int = 41) -> tuple[float, float]:
        """Min and max reachable bucket angle [rad] over the tilt stroke at a lift stroke."""
        smax = self.linkage.stroke_limits[1]
        vals = []
        for s2 in np.linspace(0.0, smax, n):
            try:
                vals.append(self.linkage.solve(lift_stroke, s2).bucket_angle)
            except InputError:
                continue
        if not vals:
            raise InputError(f"{self.name}: no tilt stroke closes the linkage at lift stroke "
                             f"{lift_stroke:g} m")
        return min(vals), max(vals)

    def breakout(self) -> dict[str, float]:
        """Breakout force [N] per SAE J732 / ISO 14397-2 at relief pressure.

        Vertical upward force exerted 100 mm behind the cutting-edge tip, bucket floor level
        on the ground, boom lowest: via the tilt circuit (bucket rotating about its hinge pin,
        lift locked) and via the lift circuit (boom rotating about its pivot, tilt locked).
        Member and bucket weights are included (the machine lifts them too). Also returns
        the tipping-limited force (static moment about the front-tyre contact, rear free).
        """
        s1, s2 = self.dig_strokes
        lk = self.linkage
        pose = lk.solve(s1, s2)
        point = self.bucket.cutting_edge - np.array([BREAKOUT_OFFSET, 0.0])
        jac = lk._jacobian(pose, point)
        grad_v = lk._grad_potential(pose, 0.0, np.zeros(2))
        out = {}
        for j, name, cyl in ((1, "tilt", lk.design.tilt_cylinder), (0, "lift", lk.design.lift_cylinder)):
            dz = jac[1, j]  # upward speed of the point per unit stroke
            # relief force in the direction that raises the point: head side if extending raises it
            f_relief = cyl.relief_pressure * (cyl.head_area if dz > 0 else -cyl.annulus_area)
            # equilibrium f = -dz * (-F) + dV/ds  ->  F = (f - dV/ds) / dz
            out[f"breakout_force_{name}_N"] = float((f_relief - grad_v[j]) / dz)
        x_point = pose.bucket_point(point)[0]
        m = self.vehicle.operating_weight
        tip_limit = m * GRAVITY * (0.0 - self.vehicle.cg[0]) / (x_point - 0.0)
        out["tipping_limited_breakout_N"] = float(tip_limit)
        return out

    def lift_capacity(self, n: int = 25) -> float:
        """Hydraulic lift capacity [N] (ISO 14397-2 sense): largest vertical load at the bucket's
        load centroid that the lift circuit at relief pressure raises over the whole lift range,
        bucket racked fully back (tilt locked at the carry rack-back); weights included."""
        lk = self.linkage
        smax = lk.stroke_limits[0]
        s2 = self._carry_rackback_stroke()
        cyl = lk.design.lift_cylinder
        loads = []
        for s1 in np.linspace(0.0, smax, n):
            pose = lk.solve(s1, s2)
            jac = lk._jacobian(pose, self.bucket.load_centroid)
            g = lk._grad_potential(pose, 0.0, np.zeros(2))[0]
            loads.append((cyl.relief_pressure * cyl.head_area - g) / jac[1, 0])
        return float(min(loads))

    def standard_strokes(self) -> list[tuple[float, float]]:
        """(lift, tilt) strokes [m] of the standard poses: dig, tilt-back at ground, carry,
        full lift racked back, full lift at 45 deg dump (for plots)."""
        s1max, s2max = self.linkage.stroke_limits
        s2_45 = self.linkage.tilt_stroke_for_angle(s1max, math.radians(-45.0))
        return [self.dig_strokes, (0.0, s2max), (self.carry_lift_stroke, s2max), (s1max, s2max),
                (s1max, s2_45)]

    def _carry_rackback_stroke(self) -> float:
        return self.linkage.stroke_limits[1]

    @cached_property
    def _ratings(self) -> dict[str, float]:
        lk, v = self.linkage, self.vehicle
        s1max, s2max = lk.stroke_limits
        s1, s2_dig = self.dig_strokes
        dig = lk.solve(s1, s2_dig)
        top = lk.solve(s1max, 0.0)
        th_min_top, _ = self._theta_range(s1max)
        s2_45 = lk.tilt_stroke_for_angle(s1max, math.radians(-45.0))
        dump45 = lk.solve(s1max, s2_45)
        tip45 = dump45.bucket_point(self.bucket.cutting_edge)
        carry = lk.solve(self.carry_lift_stroke, s2max)
        ground_back = lk.solve(0.0, s2max)
        # level lift: tilt cylinder locked at the dig stroke, boom raised through its range
        angles = [lk.solve(s, s2_dig).bucket_angle for s in np.linspace(0.0, s1max, 25)]
        out = {
            "hinge_pin_height_max_m": float(top.hinge[1]),
            "dump_clearance_m": float(tip45[1]),
            "dump_reach_m": float(tip45[0] - v.tyre_rolling_radius),
            "dump_angle_max_deg": float(-math.degrees(th_min_top)),
            "tilt_back_ground_deg": float(math.degrees(ground_back.bucket_angle)),
            "tilt_back_carry_deg": float(math.degrees(carry.bucket_angle)),
            "level_lift_deviation_deg": float(math.degrees(max(abs(a - angles[0]) for a in angles))),
            "dig_floor_height_m": self.floor_height(dig),
            "dig_bucket_angle_deg": float(math.degrees(dig.bucket_angle)),
        }
        out.update(self.breakout())
        out["lift_capacity_N"] = self.lift_capacity()
        return out

    def ratings(self) -> dict[str, float]:
        """Kinematic and force ratings (SI, angles in degrees as named).

        * ``hinge_pin_height_max_m``: hinge-pin height at full lift;
        * ``dump_clearance_m``, ``dump_reach_m``: cutting-edge height above ground and its
          reach ahead of the front tyres at full lift and 45 deg dump (SAE J732);
        * ``dump_angle_max_deg`` at full lift; ``tilt_back_ground_deg`` (boom lowest) and
          ``tilt_back_carry_deg`` (carry position) with the tilt cylinder fully extended;
        * ``level_lift_deviation_deg``: largest change of the bucket angle over the lift
          range with the tilt cylinder locked at the dig stroke;
        * breakout forces (:meth:`breakout`) and ``lift_capacity_N`` (:meth:`lift_capacity`).
        """
        return dict(self._ratings)

    def summary(self) -> MachineSummary:
        """Everything ``wheelloader bucket show --json`` prints (SI, angles in degrees as named)."""
        v = self.vehicle
        return MachineSummary(
            class_name=self.name, description=self.config.description,
            **vars(self.bucket.summary()),
            spec_capacity_m3=v.spec_capacity, bucket_depth_L1_m=self.bucket_depth,
            **self.ratings(),
            rated_load_kg=v.rated_load, operating_weight_kg=v.operating_weight,
            wheelbase_m=v.wheelbase, tyre_size=v.tyre_size, tyre_rolling_radius_m=v.tyre_rolling_radius,
            front_axle_xz_m=tuple(v.front_axle.tolist()), rear_axle_xz_m=tuple(v.rear_axle.tolist()),
            cg_xz_m=tuple(v.cg), breakout_rating_N=v.breakout_rating,
            dump_clearance_rating_m=v.dump_clearance_rating,
            lift_stroke_max_m=self.linkage.stroke_limits[0], tilt_stroke_max_m=self.linkage.stroke_limits[1],
        )


def load_machine(path: str | Path) -> Machine:
    """Load a machine YAML (schema :class:`MachineConfig`); InputError on any bad field."""
    config = load_yaml(path, MachineConfig)
    try:
        return Machine(config)
    except InputError as exc:  # a value valid on its own that the assembled machine cannot use
        raise InputError(str(exc), source=str(path)) from None
