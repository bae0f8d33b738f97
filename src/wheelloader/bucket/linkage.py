"""Planar Z-bar (reverse) loader linkage: closed-form kinematics, Jacobian and statics.

Frame of the front frame ("machine frame"): origin on the ground directly below the
front-axle centre, ``x`` forward (travel direction), ``z`` up; the linkage lives in
this x-z plane (world ``y`` = left = hinge-pin axis). Angles are counter-clockwise
positive as seen with x to the right and z up, which is a rotation about -y in the
3-D right-handed world (x forward, y left, z up).

Members and hard points (names used in the YAML, all given in the reference pose,
boom fully lowered and bucket floor level, bucket angle 0):

* frame: ``boom_pivot`` A, ``lift_cylinder_base`` C, ``tilt_cylinder_base`` E
* boom (rotates about A): ``lift_cylinder_rod`` D, ``rocker_pivot`` F, ``bucket_hinge`` G
* rocker / bell crank (rotates about F): ``tilt_cylinder_rod`` H, ``rocker_link`` K
* link: K to J;  bucket (rotates about G): ``bucket_link`` J

Loop closure, each an intersection of two circles (branch kept from the reference):
D from |AD| and |CD| = l1; H from |FH| and |EH| = l2; J from |GJ| and |KJ|.
Velocities from the differentiated constraints (2x2 systems), statics by virtual work:
for generalised strokes s = (s1 lift, s2 tilt), cylinder circuit forces (positive =
pushing the cylinder apart) f = -J^T w + dV/ds, with w = (Fx, Fz, tau) the wrench the
load applies to the bucket at a point and V the potential energy of the members.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydantic import ValidationInfo, field_validator

from ..config import ConfigModel, quantity
from ..constants import GRAVITY
from ..errors import InputError

__all__ = ["CylinderSpec", "LinkageDesign", "ZBarLinkage", "Pose", "GRAVITY"]

Point = tuple[float, float]


class CylinderSpec(ConfigModel):
    """One hydraulic circuit: identical cylinders acting in parallel (SI)."""

    bore: float = quantity(unit="m", gt=0, le=1, description="piston (bore) diameter")
    rod: float = quantity(unit="m", gt=0, le=1, description="rod diameter")
    closed_length: float = quantity(unit="m", gt=0, le=10, description="pin-to-pin length fully retracted")
    stroke: float = quantity(unit="m", gt=0, le=5, description="stroke")
    count: int = quantity(1, unit="1", ge=1, le=4, description="cylinders in parallel")
    relief_pressure: float = quantity(unit="Pa", gt=0, le=60e6, description="circuit relief pressure")
    mass: float = quantity(0.0, unit="kg", ge=0, le=5000, description="mass of one cylinder")

    @field_validator("rod")
    @classmethod
    def _rod_fits(cls, rod: float, info: ValidationInfo) -> float:
        bore = info.data.get("bore")
        if bore is not None and rod >= bore:
            raise ValueError(f"must be smaller than bore = {bore:g} m")
        return rod

    @property
    def head_area(self) -> float:
        """Total piston area of the circuit [m^2] (pushing side)."""
        return self.count * math.pi * self.bore ** 2 / 4

    @property
    def annulus_area(self) -> float:
        """Total annulus area of the circuit [m^2] (pulling side)."""
        return self.count * math.pi * (self.bore ** 2 - self.rod ** 2) / 4


class LinkageDesign(ConfigModel):
    """Hard points [m] in the machine frame (reference pose), cylinders and member masses."""

    boom_pivot: Point
    lift_cylinder_base: Point
    tilt_cylinder_base: Point
    lift_cylinder_rod: Point
    rocker_pivot: Point
    bucket_hinge: Point
    tilt_cylinder_rod: Point
    rocker_link: Point
    bucket_link: Point
    lift_cylinder: CylinderSpec
    tilt_cylinder: CylinderSpec
    boom_mass: float = quantity(0.0, unit="kg", ge=0, le=1e5, description="boom mass")
    boom_cg: Point | None = None
    rocker_mass: float = quantity(0.0, unit="kg", ge=0, le=1e5, description="rocker (bell crank) mass")
    rocker_cg: Point | None = None
    link_mass: float = quantity(0.0, unit="kg", ge=0, le=1e5, description="tilt link mass")

    @field_validator("boom_pivot", "lift_cylinder_base", "tilt_cylinder_base", "lift_cylinder_rod",
                     "rocker_pivot", "bucket_hinge", "tilt_cylinder_rod", "rocker_link", "bucket_link",
                     "boom_cg", "rocker_cg")
    @classmethod
    def _finite(cls, p: Point | None) -> Point | None:
        if p is not None and not all(math.isfinite(v) and abs(v) < 100 for v in p):
            raise ValueError("must be two finite coordinates within 100 m")
        return p


@dataclass(frozen=True)
class Pose:
    """Pose of every member for strokes (s1, s2) [m]; points (x, z) [m] in the machine frame.

    ``boom_angle`` and ``rocker_angle`` [rad] are rotations from the reference pose;
    ``bucket_angle`` [rad] is the absolute angle of the bucket floor above horizontal
    (positive = tilted back / racked, negative = dumping).
    """

    lift_stroke: float
    tilt_stroke: float
    points: dict[str, np.ndarray]
    boom_angle: float
    rocker_angle: float
    bucket_angle: float
    velocity: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    @property
    def hinge(self) -> np.ndarray:
        """Bucket hinge pin (x, z) [m]."""
        return self.points["G"]

    def bucket_point(self, body_xz: np.ndarray) -> np.ndarray:
        """Machine-frame (x, z) [m] of a bucket body-frame point (x, z) [m]."""
        return self.points["G"] + _rot(self.bucket_angle) @ np.asarray(body_xz, dtype=float)


def _rot(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _perp(r: np.ndarray) -> np.ndarray:
    return np.array([-r[1], r[0]])


def _circles(p: np.ndarray, r1: float, q: np.ndarray, r2: float, side: float, what: str) -> np.ndarray:
    """Intersection of circle (p, r1) and circle (q, r2) on the given side (+1 left of p->q)."""
    d_vec = q - p
    d = math.hypot(*d_vec)
    if d < 1e-12:
        raise InputError(f"linkage {what}: coincident circle centres")
    a = (r1 * r1 - r2 * r2 + d * d) / (2 * d)
    h2 = r1 * r1 - a * a
    if h2 < 0:
        gap = max(d - (r1 + r2), abs(r1 - r2) - d)  # how far the circles miss each other
        raise InputError(f"linkage {what}: loop cannot close (pose unreachable, short by {gap:.4g} m)")
    u = d_vec / d
    return p + a * u + side * math.sqrt(h2) * _perp(u)


class ZBarLinkage:
    """Kinematics and statics of a Z-bar linkage (SI units).

    ``bucket_mass`` [kg] and ``bucket_cg`` (body frame, m) add the bucket's weight to the
    potential energy (the statics include it); pass the shell mass of a
    :class:`~wheelloader.bucket.geometry.Bucket`.
    """

    def __init__(self, design: LinkageDesign, *, bucket_mass: float = 0.0,
                 bucket_cg: tuple[float, float] = (0.0, 0.0)) -> None:
        self.design = design
        self.bucket_mass = float(bucket_mass)
        self.bucket_cg = np.asarray(bucket_cg, dtype=float)
        d = design
        self.ref = {k: np.asarray(getattr(d, n), dtype=float) for k, n in (
            ("A", "boom_pivot"), ("C", "lift_cylinder_base"), ("E", "tilt_cylinder_base"),
            ("D", "lift_cylinder_rod"), ("F", "rocker_pivot"), ("G", "bucket_hinge"),
            ("H", "tilt_cylinder_rod"), ("K", "rocker_link"), ("J", "bucket_link"))}
        r = self.ref
        self.len = {
            "AD": _dist(r["A"], r["D"]), "FH": _dist(r["F"], r["H"]), "FK": _dist(r["F"], r["K"]),
            "GJ": _dist(r["G"], r["J"]), "KJ": _dist(r["K"], r["J"]),
        }
        # branch of each circle intersection, kept from the reference pose
        self._side = {
            "D": _side(r["A"], r["C"], r["D"]),
            "H": _side(r["F"], r["E"], r["H"]),
            "J": _side(r["G"], r["K"], r["J"]),
            "K": _side(r["F"], r["J"], r["K"]),
        }
        self.ref_lengths = (_dist(r["C"], r["D"]), _dist(r["E"], r["H"]))
        self.ref_strokes = (self.ref_lengths[0] - d.lift_cylinder.closed_length,
                            self.ref_lengths[1] - d.tilt_cylinder.closed_length)
        self._gj_ref_angle = math.atan2(*(r["J"] - r["G"])[::-1])
        for name, cyl, s in (("lift", d.lift_cylinder, self.ref_strokes[0]),
                             ("tilt", d.tilt_cylinder, self.ref_strokes[1])):
            if not (-1e-9 <= s <= cyl.stroke + 1e-9):
                raise InputError(field=f"linkage.{name}_cylinder.closed_length", value=cyl.closed_length,
                                 allowed=f"reference pose needs stroke {s:.4g}, not in [0, {cyl.stroke:g}] m")
        self._boom_cg = np.asarray(d.boom_cg if d.boom_cg is not None else 0.5 * (r["A"] + r["G"]))
        self._rocker_cg = np.asarray(d.rocker_cg if d.rocker_cg is not None else r["F"])

    @property
    def stroke_limits(self) -> tuple[float, float]:
        """Maximum (lift, tilt) strokes [m]; the minimum is 0 (fully retracted)."""
        return self.design.lift_cylinder.stroke, self.design.tilt_cylinder.stroke

    # ----- kinematics ----------------------------------------------------------------------
    def _check_strokes(self, s1: float, s2: float) -> None:
        for name, s, smax in (("lift_stroke", s1, self.stroke_limits[0]),
                              ("tilt_stroke", s2, self.stroke_limits[1])):
            if not (math.isfinite(s) and -1e-12 <= s <= smax + 1e-12):
                raise InputError(field=name, value=s, allowed=f"must be within [0, {smax:g}] m")

    def _boom(self, phi: float) -> dict[str, np.ndarray]:
        r, a = self.ref, self.ref["A"]
        rot = _rot(phi)
        return {k: a + rot @ (r[k] - a) for k in ("D", "F", "G")}

    def _boom_state(self, l1: float) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """Boom rotation [rad] and points D, F, G for lift-cylinder length l1 [m]."""
        r = self.ref
        D = _circles(r["A"], self.len["AD"], r["C"], l1, self._side["D"], "boom (lift cylinder)")
        phi_b = _angle_between(r["D"] - r["A"], D - r["A"])
        boom = self._boom(phi_b)
        return phi_b, D, boom["F"], boom["G"]

    def solve(self, lift_stroke: float, tilt_stroke: float) -> Pose:
        """Forward kinematics: strokes [m] -> :class:`Pose` (raises InputError if unreachable)."""
        self._check_strokes(lift_stroke, tilt_stroke)
        d, r, L = self.design, self.ref, self.len
        l1 = d.lift_cylinder.closed_length + lift_stroke
        l2 = d.tilt_cylinder.closed_length + tilt_stroke
        try:
            phi_b, D, F, G = self._boom_state(l1)
            H = _circles(F, L["FH"], r["E"], l2, self._side["H"], "rocker (tilt cylinder)")
            phi_r = _angle_between(_rot(phi_b) @ (r["H"] - r["F"]), H - F) + phi_b
            K = F + _rot(phi_r) @ (r["K"] - r["F"])
            J = _circles(G, L["GJ"], K, L["KJ"], self._side["J"], "bucket (tilt link)")
        except InputError as exc:
            raise InputError(field="lift_stroke/tilt_stroke", value=(float(lift_stroke), float(tilt_stroke)),
                             allowed=f"a stroke pair the linkage can assemble ({exc})") from None
        theta = _wrap(math.atan2(*(J - G)[::-1]) - self._gj_ref_angle)
        pts = {"A": r["A"], "C": r["C"], "E": r["E"], "D": D, "F": F, "G": G, "H": H, "K": K, "J": J}
        return Pose(float(lift_stroke), float(tilt_stroke), pts, phi_b, phi_r, theta)

    def velocities(self, pose: Pose, s1_dot: float, s2_dot: float) -> dict[str, object]:
        """Point velocities [m/s] and member angular rates [rad/s] for stroke rates [m/s].

        Differentiates each loop constraint |X - P|^2 = r^2 (2x2 linear system per loop).
        Returns dict with point velocities ``v_D`` ... and ``w_boom``, ``w_rocker``, ``w_bucket``.
        """
        p = pose.points
        d = self.design
        l1 = d.lift_cylinder.closed_length + pose.lift_stroke
        l2 = d.tilt_cylinder.closed_length + pose.tilt_stroke
        zero = np.zeros(2)
        vD = _solve2(p["D"] - p["A"], 0.0, p["D"] - p["C"], l1 * s1_dot)
        w_b = _cross(p["D"] - p["A"], vD) / float((p["D"] - p["A"]) @ (p["D"] - p["A"]))
        vF = w_b * _perp(p["F"] - p["A"])
        vG = w_b * _perp(p["G"] - p["A"])
        vH = _solve2(p["H"] - p["F"], float((p["H"] - p["F"]) @ vF), p["H"] - p["E"], l2 * s2_dot)
        w_r = _cross(p["H"] - p["F"], vH - vF) / float((p["H"] - p["F"]) @ (p["H"] - p["F"]))
        vK = vF + w_r * _perp(p["K"] - p["F"])
        vJ = _solve2(p["J"] - p["G"], float((p["J"] - p["G"]) @ vG),
                     p["J"] - p["K"], float((p["J"] - p["K"]) @ vK))
        w_k = _cross(p["J"] - p["G"], vJ - vG) / float((p["J"] - p["G"]) @ (p["J"] - p["G"]))
        return {"v_A": zero, "v_C": zero, "v_E": zero, "v_D": vD, "v_F": vF, "v_G": vG, "v_H": vH,
                "v_K": vK, "v_J": vJ, "w_boom": w_b, "w_rocker": w_r, "w_bucket": w_k}

    def jacobian(self, lift_stroke: float, tilt_stroke: float,
                 body_point: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """3x2 Jacobian d(x_P, z_P, bucket_angle)/d(s1, s2) of a bucket body point P [m/m, rad/m]."""
        pose = self.solve(lift_stroke, tilt_stroke)
        return self._jacobian(pose, np.asarray(body_point, dtype=float))

    def _jacobian(self, pose: Pose, body_point: np.ndarray) -> np.ndarray:
        rP = _rot(pose.bucket_angle) @ body_point
        cols = []
        for rates in ((1.0, 0.0), (0.0, 1.0)):
            v = self.velocities(pose, *rates)
            vP = v["v_G"] + v["w_bucket"] * _perp(rP)
            cols.append([vP[0], vP[1], v["w_bucket"]])
        return np.array(cols).T

    # ----- masses and statics --------------------------------------------------------------
    def _mass_points(self, pose: Pose) -> list[tuple[float, np.ndarray]]:
        """(mass [kg], position (x, z) [m]) of every lumped mass of the working device."""
        d, p = self.design, pose.points
        out = []
        rot_b = _rot(pose.boom_angle)
        out.append((d.boom_mass, p["A"] + rot_b @ (self._boom_cg - self.ref["A"])))
        out.append((d.rocker_mass, p["F"] + _rot(pose.rocker_angle) @ (self._rocker_cg - self.ref["F"])))
        out.append((d.link_mass, 0.5 * (p["K"] + p["J"])))
        # a cylinder is lumped at the middle of its pins (barrel and rod together)
        out.append((d.lift_cylinder.mass * d.lift_cylinder.count, 0.5 * (p["C"] + p["D"])))
        out.append((d.tilt_cylinder.mass * d.tilt_cylinder.count, 0.5 * (p["E"] + p["H"])))
        out.append((self.bucket_mass, pose.bucket_point(self.bucket_cg)))
        return out

    def potential_energy(self, pose: Pose, payload_mass: float = 0.0,
                         payload_point: tuple[float, float] = (0.0, 0.0)) -> float:
        """Gravitational potential energy [J] of members, bucket and payload (z = 0 datum)."""
        v = sum(m * GRAVITY * x[1] for m, x in self._mass_points(pose))
        return v + payload_mass * GRAVITY * pose.bucket_point(np.asarray(payload_point))[1]

    def _grad_potential(self, pose: Pose, payload_mass: float, payload_point: np.ndarray) -> np.ndarray:
        d = self.design
        grad = np.zeros(2)
        for j, rates in enumerate(((1.0, 0.0), (0.0, 1.0))):
            v = self.velocities(pose, *rates)
            rb = _rot(pose.boom_angle) @ (self._boom_cg - self.ref["A"])
            rr = _rot(pose.rocker_angle) @ (self._rocker_cg - self.ref["F"])
            vz = [
                (d.boom_mass, (v["w_boom"] * _perp(rb))[1]),
                (d.rocker_mass, (v["v_F"] + v["w_rocker"] * _perp(rr))[1]),
                (d.link_mass, 0.5 * (v["v_K"] + v["v_J"])[1]),
                (d.lift_cylinder.mass * d.lift_cylinder.count, 0.5 * v["v_D"][1]),
                (d.tilt_cylinder.mass * d.tilt_cylinder.count, 0.5 * v["v_H"][1]),
            ]
            for m, pt in ((self.bucket_mass, self.bucket_cg), (payload_mass, payload_point)):
                r = _rot(pose.bucket_angle) @ pt
                vz.append((m, (v["v_G"] + v["w_bucket"] * _perp(r))[1]))
            grad[j] = GRAVITY * sum(m * z for m, z in vz)
        return grad

    def cylinder_forces(self, lift_stroke: float, tilt_stroke: float, force_xz: tuple[float, float] = (0, 0),
                        torque: float = 0.0, point: tuple[float, float] = (0.0, 0.0), *,
                        payload_mass: float = 0.0, payload_point: tuple[float, float] = (0.0, 0.0),
                        include_weight: bool = True) -> dict[str, float]:
        """Lift and tilt circuit forces [N] and pressures [Pa] holding a bucket wrench statically.

        ``force_xz`` [N] and ``torque`` [N m, counter-clockwise in the x-z view = -M_y] are the
        resultant the load (e.g. the DEM material) applies to the bucket, ``point`` the
        body-frame point [m] where the force acts. Virtual work: f = -J^T w + dV/ds.
        Positive force = cylinder pushed apart by its oil (head side pressurised): pressure =
        f / head area; negative force: rod side, pressure = -f / annulus area.
        """
        pose = self.solve(lift_stroke, tilt_stroke)
        return self._forces(pose, np.asarray(force_xz, dtype=float), float(torque),
                            np.asarray(point, dtype=float), payload_mass,
                            np.asarray(payload_point, dtype=float), include_weight)

    def _forces(self, pose: Pose, force: np.ndarray, torque: float, point: np.ndarray,
                payload_mass: float, payload_point: np.ndarray, include_weight: bool) -> dict[str, float]:
        jac = self._jacobian(pose, point)
        w = np.array([force[0], force[1], torque])
        f = -jac.T @ w
        if include_weight:
            f = f + self._grad_potential(pose, payload_mass, payload_point)
        out: dict[str, float] = {"lift_force_N": float(f[0]), "tilt_force_N": float(f[1])}
        circuits = (("lift", self.design.lift_cylinder, f[0]), ("tilt", self.design.tilt_cylinder, f[1]))
        for name, cyl, fi in circuits:
            if fi >= 0:
                out[f"{name}_pressure_Pa"] = float(fi / cyl.head_area)
                out[f"{name}_side"] = "head"  # type: ignore[assignment]
            else:
                out[f"{name}_pressure_Pa"] = float(-fi / cyl.annulus_area)
                out[f"{name}_side"] = "rod"  # type: ignore[assignment]
        return out

    # ----- inverse kinematics --------------------------------------------------------------
    def lift_stroke_for_hinge_height(self, hinge_height: float) -> float:
        """Lift stroke [m] that puts the hinge pin at ``hinge_height`` [m] (InputError if impossible)."""
        r, d = self.ref, self.design
        ag = r["G"] - r["A"]
        radius = math.hypot(*ag)
        sin_arg = (hinge_height - r["A"][1]) / radius
        if abs(sin_arg) > 1:
            raise InputError(field="hinge_height", value=hinge_height,
                             allowed=f"must be within the boom reach [{r['A'][1] - radius:.3f}, "
                                     f"{r['A'][1] + radius:.3f}] m")
        # G in front of the pivot: the boom angle branch with cos > 0
        phi_g = math.asin(sin_arg) - math.atan2(ag[1], ag[0])
        D = self._boom(phi_g)["D"]
        s1 = _dist(r["C"], D) - d.lift_cylinder.closed_length
        if not (-1e-9 <= s1 <= d.lift_cylinder.stroke + 1e-9):
            raise InputError(field="hinge_height", value=hinge_height,
                             allowed=f"needs lift stroke {s1:.4g} m, not in [0, {d.lift_cylinder.stroke:g}]")
        s1 = float(min(max(s1, 0.0), d.lift_cylinder.stroke))
        # the forward loop keeps the reference branch; a pose beyond a dead point is not reachable
        if abs(self._boom_state(d.lift_cylinder.closed_length + s1)[3][1] - hinge_height) > 1e-6:
            raise InputError(field="hinge_height", value=hinge_height,
                             allowed="not reachable without passing the lift cylinder's dead point")
        return s1

    def tilt_stroke_for_angle(self, lift_stroke: float, bucket_angle: float) -> float:
        """Tilt stroke [m] giving ``bucket_angle`` [rad] at ``lift_stroke`` [m] (closed form)."""
        self._check_strokes(lift_stroke, 0.0)
        r, L, d = self.ref, self.len, self.design
        phi_b, _, F, G = self._boom_state(d.lift_cylinder.closed_length + lift_stroke)
        J = G + _rot(bucket_angle) @ (r["J"] - r["G"])
        try:
            K = _circles(F, L["FK"], J, L["KJ"], self._side["K"], "tilt link (inverse)")
        except InputError as exc:
            raise InputError(field="bucket_angle", value=math.degrees(bucket_angle),
                             allowed=f"[deg] a bucket angle the linkage can reach at lift stroke "
                                     f"{lift_stroke:.4g} m ({exc})") from None
        phi_r = _angle_between(_rot(phi_b) @ (r["K"] - r["F"]), K - F) + phi_b
        H = F + _rot(phi_r) @ (r["H"] - r["F"])
        s2 = _dist(r["E"], H) - d.tilt_cylinder.closed_length
        if not (-1e-9 <= s2 <= d.tilt_cylinder.stroke + 1e-9):
            raise InputError(field="bucket_angle", value=math.degrees(bucket_angle),
                             allowed=f"[deg] needs tilt stroke {s2:.4g}, "
                                     f"not in [0, {d.tilt_cylinder.stroke:g}] m")
        s2 = float(min(max(s2, 0.0), d.tilt_cylinder.stroke))
        # the forward loops keep their reference branches: reject a pose on the other assembly
        if abs(_wrap(self.solve(lift_stroke, s2).bucket_angle - bucket_angle)) > 1e-6:
            raise InputError(field="bucket_angle", value=math.degrees(bucket_angle),
                             allowed="[deg] not reachable on the linkage's assembly branch")
        return s2

    def inverse(self, hinge_height: float, bucket_angle: float) -> tuple[float, float]:
        """Inverse kinematics: hinge-pin height [m] and bucket angle [rad] -> (lift, tilt) strokes [m]."""
        s1 = self.lift_stroke_for_hinge_height(hinge_height)
        return s1, self.tilt_stroke_for_angle(s1, bucket_angle)

    def link_lengths(self, pose: Pose) -> dict[str, float]:
        """Every rigid distance of the pose [m] (for loop-closure checks)."""
        p = pose.points
        return {"AD": _dist(p["A"], p["D"]), "AF": _dist(p["A"], p["F"]), "AG": _dist(p["A"], p["G"]),
                "DF": _dist(p["D"], p["F"]), "FG": _dist(p["F"], p["G"]), "DG": _dist(p["D"], p["G"]),
                "FH": _dist(p["F"], p["H"]), "FK": _dist(p["F"], p["K"]), "HK": _dist(p["H"], p["K"]),
                "KJ": _dist(p["K"], p["J"]), "GJ": _dist(p["G"], p["J"]),
                "CD": _dist(p["C"], p["D"]), "EH": _dist(p["E"], p["H"])}


def _dist(a: np.ndarray, b: np.ndarray) -> float:
    return float(math.hypot(*(np.asarray(b) - np.asarray(a))))


def _side(p: np.ndarray, q: np.ndarray, x: np.ndarray) -> float:
    c = _cross(q - p, x - p)
    if abs(c) < 1e-12:
        raise InputError(f"linkage hard points are collinear at the reference pose ({p}, {q}, {x})")
    return 1.0 if c > 0 else -1.0


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _angle_between(u: np.ndarray, v: np.ndarray) -> float:
    return math.atan2(_cross(u, v), float(u @ v))


def _solve2(n1: np.ndarray, b1: float, n2: np.ndarray, b2: float) -> np.ndarray:
    """Solve n1 . x = b1, n2 . x = b2 (2x2); singular = linkage at a dead point."""
    m = np.array([n1, n2], dtype=float)
    det = float(np.linalg.det(m))
    if abs(det) < 1e-12 * (np.linalg.norm(n1) * np.linalg.norm(n2) + 1e-300):
        raise InputError("linkage at a dead point (singular velocity constraint)")
    return np.linalg.solve(m, np.array([b1, b2]))
