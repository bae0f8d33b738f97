"""Parametric loader bucket: inner profile, ISO 7546 capacities, steel shell, triangle mesh.

Body frame of the bucket (used by the mesh, the linkage and the DEM motion):
origin at the centre of the bucket hinge pin (mid-width), ``x`` along the inner
floor towards the cutting edge, ``y`` along the hinge-pin axis (to the left of
the machine), ``z = x cross y`` up when the floor is level. The bucket is
symmetric about ``y = 0``; the profile lives in the x-z plane. All lengths in m,
angles in the config in degrees (converted to rad internally), mass in kg.

Profile, from the cutting edge backwards: straight floor (length ``floor_length``
from the cutting-edge tip to the corner where the floor line meets the back-wall
line), heel fillet of radius ``heel_radius``, back wall of height
``back_wall_height`` above the floor leaning back by ``back_wall_angle`` from the
floor normal, spill guard of length ``spill_guard_height`` bent forward by
``spill_guard_angle`` from the back-wall direction. The cutting edge has its
bevel (``lip_angle``) on the underside, so the tip lies on the inner floor line
and the outer floor is ``plate_thickness`` lower.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from pydantic import ValidationInfo, field_validator

from ..config import ConfigModel, quantity
from ..constants import STEEL_DENSITY
from ..errors import InputError
from ..results import Result
from ..validation import check_range

__all__ = ["BucketDesign", "Bucket", "BucketSummary", "Capacity", "heap_volume", "fit_to_capacity",
           "STEEL_DENSITY"]


def _validated_before(info: ValidationInfo, *names: str) -> dict | None:
    """The earlier fields a cross-field check needs, or None if one of them failed (its own
    error is reported then)."""
    return info.data if all(k in info.data for k in names) else None


def _heel_fits(radius: float, d: dict) -> None:
    """ValueError unless the heel fillet of ``radius`` [m] fits the floor and the back wall."""
    lean = math.radians(d["back_wall_angle_deg"])
    tangent = radius / math.tan(0.5 * (math.pi / 2 + lean))
    if tangent >= min(d["floor_length"], d["back_wall_height"] / math.cos(lean)):
        raise ValueError("does not fit the floor and back wall (tangent length "
                         f"{tangent:.4g} m >= floor or wall length)")


def _wall_in_front_of_pin(x: float, d: dict) -> None:
    """ValueError unless the hinge pin ``x`` [m] behind the corner lies behind the back wall."""
    lean = math.radians(d["back_wall_angle_deg"])
    need = d["hinge_above_floor"] * math.tan(lean) + d["plate_thickness"]
    if x <= need:
        raise ValueError(f"puts the back wall behind the pin; needs > {need:.4g} m")


#: Cross-field checks of :class:`BucketDesign`: field -> (check, the earlier fields it reads).
_CROSS_FIELD_CHECKS = {
    "heel_radius": (_heel_fits, ("floor_length", "back_wall_height", "back_wall_angle_deg")),
    "hinge_behind_corner": (
        _wall_in_front_of_pin,
        ("back_wall_angle_deg", "hinge_above_floor", "plate_thickness"),
    ),
}


class BucketDesign(ConfigModel):
    """Dimensions of a parametric loader bucket (SI; angles in degrees)."""

    inner_width: float = quantity(2.88, unit="m", gt=0, le=10, description="inner width between side plates")
    floor_length: float = quantity(1.1407, unit="m", gt=0, le=5,
                                   description="floor length, cutting-edge tip to back-wall line (L1)")
    back_wall_height: float = quantity(1.0, unit="m", gt=0, le=5, description="back-wall height above floor")
    back_wall_angle_deg: float = quantity(10.0, unit="deg", ge=-20, le=45,
                                          description="back-wall lean backwards from the floor normal")
    heel_radius: float = quantity(0.35, unit="m", ge=0, le=3, description="heel fillet radius")
    lip_angle_deg: float = quantity(30.0, unit="deg", gt=5, le=90, description="cutting-edge bevel angle")
    spill_guard_height: float = quantity(0.25, unit="m", ge=0, le=3, description="spill-guard plate length")
    spill_guard_angle_deg: float = quantity(35.0, unit="deg", ge=0, le=80,
                                            description="spill-guard bend forward from the back wall")
    side_plate_cutback: float = quantity(0.0, unit="m", ge=0, le=1,
                                         description="sagitta of a concave side-plate edge (0 = straight)")
    plate_thickness: float = quantity(0.025, unit="m", gt=0, le=0.2, description="steel plate thickness")
    hinge_above_floor: float = quantity(0.30, unit="m", gt=0, le=3,
                                        description="hinge pin height above the inner floor line")
    hinge_behind_corner: float = quantity(0.30, unit="m", gt=0, le=3,
                                          description="hinge pin distance behind the floor/back-wall corner")
    teeth_count: int = quantity(0, unit="1", ge=0, le=40, description="number of teeth (0 = plain lip)")
    tooth_length: float = quantity(0.15, unit="m", gt=0, le=1, description="tooth length beyond the lip")
    density: float = quantity(STEEL_DENSITY, unit="kg/m^3", gt=0, le=20000, description="shell density")

    # cross-field checks as field validators (earlier fields in ``info.data``): an error names
    # the field and its value, not the whole bucket
    @field_validator(*_CROSS_FIELD_CHECKS)
    @classmethod
    def _cross_field(cls, value: float, info: ValidationInfo) -> float:
        check, needs = _CROSS_FIELD_CHECKS[info.field_name]
        d = _validated_before(info, *needs)
        if d is not None:
            check(value, d)
        return value


def heap_volume(strike_length: float, width: float) -> float:
    """ISO 7546 / SAE J742 top (heap) volume [m^3] of a 2:1 heap on a b x W strike opening.

    A hipped roof with all faces at 1:2 slope on the rectangle b x W: with a = min(b, W)
    and c = max(b, W), V_T = a^2 c / 8 - a^3 / 24 (for loaders b < W: V_T = b^2 W/8 - b^3/24).
    """
    if strike_length < 0 or width < 0:
        raise InputError(field="strike_length/width", value=(strike_length, width), allowed="must be >= 0 m")
    a, c = sorted((strike_length, width))
    return a * a * c / 8.0 - a ** 3 / 24.0


def _polygon_area_centroid(pts: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed area [m^2] (counter-clockwise > 0) and centroid of a closed polygon (shoelace)."""
    x, z = pts[:, 0], pts[:, 1]
    xn, zn = np.roll(x, -1), np.roll(z, -1)
    cross = x * zn - xn * z
    area = 0.5 * cross.sum()
    cx = ((x + xn) * cross).sum() / (6.0 * area)
    cz = ((z + zn) * cross).sum() / (6.0 * area)
    return float(area), np.array([cx, cz])


def _fillet(corner: np.ndarray, d_in: np.ndarray, d_out: np.ndarray, radius: float, n: int) -> np.ndarray:
    """Arc points replacing ``corner`` between incoming direction d_in and outgoing d_out."""
    if radius <= 0 or n < 1:
        return corner[None, :]
    turn = math.acos(float(np.clip(-d_in @ d_out, -1, 1)))  # interior angle
    t = radius / math.tan(turn / 2)
    p1 = corner - d_in * t
    p2 = corner + d_out * t
    bis = (-d_in + d_out)
    bis /= np.linalg.norm(bis)
    centre = corner + bis * radius / math.sin(turn / 2)
    a1 = math.atan2(*(p1 - centre)[::-1])
    a2 = math.atan2(*(p2 - centre)[::-1])
    da = (a2 - a1 + math.pi) % (2 * math.pi) - math.pi
    ang = a1 + da * np.linspace(0.0, 1.0, n + 1)
    return centre + radius * np.column_stack([np.cos(ang), np.sin(ang)])


def _offset_polyline(pts: np.ndarray, dist: float) -> np.ndarray:
    """Offset an open polyline by ``dist`` to its left side (mitred joints)."""
    seg = np.diff(pts, axis=0)
    seg /= np.linalg.norm(seg, axis=1)[:, None]
    normals = np.column_stack([-seg[:, 1], seg[:, 0]])  # left-hand normal
    out = np.empty_like(pts)
    out[0] = pts[0] + normals[0] * dist
    out[-1] = pts[-1] + normals[-1] * dist
    for i in range(1, len(pts) - 1):
        m = normals[i - 1] + normals[i]
        m /= np.linalg.norm(m)
        out[i] = pts[i] + m * dist / max(float(m @ normals[i]), 0.2)
    return out


def _ear_clip(poly: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangulate a simple polygon (indices into ``poly``) by ear clipping.

    Each step clips the best-shaped valid ear (area over longest edge squared), which keeps
    slivers out of the side-plate caps; the point-in-ear tests are vectorised.
    """
    n = len(poly)
    idx = np.arange(n)
    area, _ = _polygon_area_centroid(poly)
    if area < 0:
        idx = idx[::-1].copy()
    tris: list[tuple[int, int, int]] = []
    while len(idx) > 3:
        p = poly[idx]
        a, b, c = np.roll(p, 1, axis=0), p, np.roll(p, -1, axis=0)
        convex = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])

        def edge(o: np.ndarray, e: np.ndarray, p: np.ndarray = p) -> np.ndarray:  # (m, m) left-of tests
            return ((e[:, None, 0] - o[:, None, 0]) * (p[None, :, 1] - o[:, None, 1])
                    - (e[:, None, 1] - o[:, None, 1]) * (p[None, :, 0] - o[:, None, 0]))

        inside = (edge(a, b) >= 0) & (edge(b, c) >= 0) & (edge(c, a) >= 0)
        m = len(idx)
        k = np.arange(m)
        # the ear's own corners do not count (nor duplicates of them)
        for off in (-1, 0, 1):
            inside[k, (k + off) % m] = False
        same = np.zeros_like(inside)
        for off in (-1, 0, 1):
            q = np.roll(p, -off, axis=0)
            same |= np.all(np.isclose(p[None, :, :], q[:, None, :], atol=1e-14), axis=2)
        inside &= ~same
        ok = (convex > 1e-14) & ~inside.any(axis=1)
        if not ok.any():
            raise RuntimeError("polygon triangulation failed (self-intersecting profile?)")
        longest = np.max(np.stack([np.sum((a - b) ** 2, 1), np.sum((b - c) ** 2, 1),
                                   np.sum((c - a) ** 2, 1)]), axis=0)
        quality = np.where(ok, convex / longest, -np.inf)
        best = int(np.argmax(quality))
        tris.append((int(idx[best - 1]), int(idx[best]), int(idx[(best + 1) % m])))
        idx = np.delete(idx, best)
    tris.append((int(idx[0]), int(idx[1]), int(idx[2])))
    return tris


@dataclass(frozen=True)
class Capacity:
    """ISO 7546 ratings: struck and heaped volume [m^3], strike length b [m], profile area [m^2]."""

    struck_m3: float
    heaped_m3: float
    strike_length_m: float
    struck_area_m2: float
    side_plate_correction_m3: float


@dataclass(frozen=True)
class BucketSummary(Result):
    """Key figures of a bucket: ISO 7546 struck and heaped capacity [m^3], strike length b [m],
    inner width and floor length [m], steel-shell mass [kg] and its CG (x, z) in the body frame [m]."""

    struck_capacity_m3: float
    heaped_capacity_m3: float
    strike_length_m: float
    inner_width_m: float
    floor_length_m: float
    shell_mass_kg: float
    shell_cg_xz_m: tuple[float, float]


class Bucket:
    """A loader bucket built from a :class:`BucketDesign` (geometry in the body frame, SI)."""

    def __init__(self, design: BucketDesign, *, arc_segments: int = 8) -> None:
        self.design = design
        self.arc_segments = int(arc_segments)

    # ----- 2-D profile -------------------------------------------------------------------------
    @cached_property
    def _profile(self) -> dict[str, np.ndarray]:
        d = self.design
        lean = math.radians(d.back_wall_angle_deg)
        z_floor = -d.hinge_above_floor
        corner = np.array([d.hinge_behind_corner, z_floor])
        tip = corner + np.array([d.floor_length, 0.0])
        up = np.array([-math.sin(lean), math.cos(lean)])
        wall_top = corner + up * (d.back_wall_height / math.cos(lean))
        heel = _fillet(corner, np.array([-1.0, 0.0]), up, d.heel_radius, self.arc_segments)
        pts = [tip, *heel, wall_top]
        if d.spill_guard_height > 0:
            g = math.pi / 2 + lean - math.radians(d.spill_guard_angle_deg)
            pts.append(wall_top + d.spill_guard_height * np.array([math.cos(g), math.sin(g)]))
        inner = np.array(pts)
        return {"inner": inner, "tip": tip, "corner": corner}

    @property
    def inner_profile(self) -> np.ndarray:
        """Inner profile (N, 2) [m] in the body frame x-z, from the cutting-edge tip to the top edge."""
        return self._profile["inner"].copy()

    @property
    def cutting_edge(self) -> np.ndarray:
        """Cutting-edge tip (x, z) [m] in the body frame."""
        return self._profile["tip"].copy()

    @property
    def outer_floor_z(self) -> float:
        """z [m] of the outer (ground-contact) floor surface in the body frame."""
        return -self.design.hinge_above_floor - self.design.plate_thickness

    @property
    def top_edge(self) -> np.ndarray:
        """Top edge of the back (spill guard, or back wall) (x, z) [m]: the rear end of the strike line."""
        return self._profile["inner"][-1].copy()

    def strike_line(self, n: int = 1) -> np.ndarray:
        """Side-plate front edge from the tip to the top edge ((n+1, 2) [m]); straight unless cut back."""
        tip, top = self.cutting_edge, self.top_edge
        s = np.linspace(0.0, 1.0, n + 1)
        pts = tip + s[:, None] * (top - tip)
        if self.design.side_plate_cutback > 0:
            dirv = (top - tip) / np.linalg.norm(top - tip)
            down = np.array([-dirv[1], dirv[0]])  # left normal of tip->top points into the bucket
            pts = pts + down * (self.design.side_plate_cutback * 4 * s * (1 - s))[:, None]
        return pts

    @cached_property
    def capacity(self) -> Capacity:
        """ISO 7546 / SAE J742 struck and heaped capacity of the bucket.

        Implemented (ISO 7546:1983, clauses 4.2-4.5 and 5.1, basic bucket; solid spill guards
        count as back sheet, clause 3.2; teeth ignored, clause 3.1): the strike plane passes
        through the cutting edge and the top edge of the back (spill guard); struck volume
        V_S = A W with A the profile area below the strike line and W the inner width; top
        volume V_T = b^2 W / 8 - b^3 / 24 (2:1 heap, b = strike length); heaped V_R = V_S + V_T.
        Side-plate correction for a concave (cut-back) side-plate front edge of depth d(s)
        below the strike line: material cannot stand steeper than 2:1 above the lowered
        edge, which loses d(s)^2 per unit length at each side plate, so
        V_S -= 2 * integral d^2 ds = 2 * (8/15) d0^2 b for the parabolic edge used here
        (our reading of the 2:1 rule; the figure of the standard was not available).
        The heel arc is resolved with 64 chords here (area error < 1e-5 relative), whatever
        the mesh resolution.
        """
        if self.arc_segments < 64:
            return Bucket(self.design, arc_segments=64).capacity
        inner = self._profile["inner"]
        tip, top = self.cutting_edge, self.top_edge
        dirv = (top - tip) / np.linalg.norm(top - tip)
        normal_up = np.array([dirv[1], -dirv[0]])
        height = (inner - tip) @ normal_up
        if np.any(height > 1e-9):
            raise InputError(field="bucket profile", value=float(height.max()),
                             allowed="the back wall must stay below the strike line (check spill guard/lean)")
        area, _ = _polygon_area_centroid(inner)
        area = abs(area)
        b = float(np.linalg.norm(top - tip))
        w = self.design.inner_width
        corr = 2.0 * (8.0 / 15.0) * self.design.side_plate_cutback ** 2 * b
        struck = area * w - corr
        return Capacity(struck, struck + heap_volume(b, w), b, area, corr)

    @property
    def load_centroid(self) -> np.ndarray:
        """Centroid (x, z) [m] of the struck profile area, used as the load point of the bucket."""
        _, c = _polygon_area_centroid(self._profile["inner"])
        return c

    # ----- steel shell -------------------------------------------------------------------------
    @cached_property
    def _section(self) -> dict[str, np.ndarray]:
        """Plate cross-section: inner profile, outer profile (offset by thickness), bevel at the tip."""
        d = self.design
        t = d.plate_thickness
        inner = self._profile["inner"]
        # profile runs tip -> back -> top; its left side is the outside of the bucket
        outer = _offset_polyline(inner, t)
        bevel = t / math.tan(math.radians(d.lip_angle_deg))
        outer[0] = inner[0] + np.array([-bevel, -t])  # bevel ends on the outer floor behind the tip
        if outer[0][0] <= outer[1][0] + 1e-6:  # very short floor segment: keep order
            outer[0][0] = outer[1][0] + 1e-6
        return {"inner": inner, "outer": outer}

    @cached_property
    def _mass_props(self) -> tuple[float, np.ndarray, float, float]:
        """(mass [kg], CG (x, z) [m], section area [m^2], side-plate area [m^2]) of the shell."""
        d = self.design
        sec = self._section
        strip = np.vstack([sec["inner"], sec["outer"][::-1]])  # plate cross-section polygon
        a_strip, c_strip = _polygon_area_centroid(strip)
        a_strip = abs(a_strip)
        chord = self.strike_line(16)[::-1][1:-1] if d.side_plate_cutback > 0 else np.empty((0, 2))
        # side plate outline: outer profile, then back along the side-plate front edge
        side = np.vstack([sec["outer"], self.top_edge[None, :], chord, self.cutting_edge[None, :]])
        a_side, c_side = _polygon_area_centroid(side)
        a_side = abs(a_side)
        t = d.plate_thickness
        v_main = a_strip * d.inner_width
        v_sides = 2.0 * a_side * t
        mass = d.density * (v_main + v_sides)
        cg = (v_main * c_strip + v_sides * c_side) / (v_main + v_sides)
        if d.teeth_count:
            v_tooth = self._tooth_volume()
            mass += d.density * v_tooth * d.teeth_count
            tip_c = self.cutting_edge + np.array([0.0, -t / 6])  # centroid of the wedge section
            cg = (cg * (mass - d.density * v_tooth * d.teeth_count)
                  + tip_c * d.density * v_tooth * d.teeth_count) / mass
        return float(mass), cg, a_strip, a_side

    def _tooth_volume(self) -> float:
        d = self.design
        width = self._tooth_width()
        # wedge: rear face 2t high, 1.5 tooth_length long (half a tooth length sits over the lip)
        return 0.5 * (2 * d.plate_thickness) * (1.5 * d.tooth_length) * width

    def _tooth_width(self) -> float:
        d = self.design
        return min(0.12, 0.5 * d.inner_width / max(d.teeth_count, 1))

    @property
    def shell_mass(self) -> float:
        """Mass of the steel shell (floor, heel, back wall, spill guard, side plates, teeth) [kg]."""
        return self._mass_props[0]

    @property
    def shell_cg(self) -> np.ndarray:
        """Centre of mass (x, z) [m] of the shell in the body frame (y = 0 by symmetry)."""
        return self._mass_props[1].copy()

    # ----- triangle mesh -----------------------------------------------------------------------
    def mesh(self, resolution: str = "coarse"):
        """Closed triangle mesh (trimesh.Trimesh) of the shell in the body frame [m].

        ``resolution``: ``"coarse"`` (width split in 4, 8 heel-arc segments) or ``"fine"``
        (width split in 24, 24 arc segments, long edges split). Inner and outer surfaces,
        side plates and rim faces form one watertight solid with outward normals; teeth
        are separate closed wedges.
        """
        import trimesh

        if resolution not in ("coarse", "fine"):
            raise InputError(field="resolution", value=resolution, allowed="'coarse' or 'fine'")
        fine = resolution == "fine"
        n_arc = 24 if fine else 8
        b = self if self.arc_segments == n_arc else Bucket(self.design, arc_segments=n_arc)
        verts, faces = b._shell_arrays(n_width=24 if fine else 4, max_edge=0.1 if fine else None)
        mesh = trimesh.Trimesh(verts, _orient_outward(verts, faces), process=True)
        if self.design.teeth_count:
            mesh = trimesh.util.concatenate([mesh, *b._teeth_meshes()])
        return mesh

    def _shell_arrays(self, n_width: int, max_edge: float | None) -> tuple[np.ndarray, np.ndarray]:
        d = self.design
        t = d.plate_thickness
        sec = self._section
        inner, outer = sec["inner"], sec["outer"]
        if max_edge is not None:
            inner, outer = _refine_pair(inner, outer, max_edge)
        n_strike = 16 if d.side_plate_cutback > 0 else 1
        if max_edge is not None:
            n_strike = max(n_strike, int(math.ceil(np.linalg.norm(self.top_edge - self.cutting_edge)
                                                    / max_edge)))
        strike = self.strike_line(n_strike)  # tip -> top
        # 2-D points: inner (tip..top), outer (tip..top), strike interior points
        pts2 = np.vstack([inner, outer, strike[1:-1]])
        ni, no = len(inner), len(outer)
        i_in = list(range(ni))
        i_out = list(range(ni, ni + no))
        i_str = [0, *range(ni + no, ni + no + len(strike) - 2), ni - 1]  # tip .. top along the strike
        # polygons: inner region (profile + strike back), plate strip, full side-plate outline
        poly_in = i_in + i_str[-2:0:-1]
        poly_full = i_str + i_out[::-1]
        half = 0.5 * d.inner_width
        ys = np.concatenate([[-half - t], np.linspace(-half, half, n_width + 1), [half + t]])
        nl = len(ys)
        vid = {}
        verts: list[tuple[float, float, float]] = []

        def v(p: int, k: int) -> int:
            key = (p, k)
            if key not in vid:
                vid[key] = len(verts)
                verts.append((pts2[p, 0], ys[k], pts2[p, 1]))
            return vid[key]

        faces: list[tuple[int, int, int]] = []

        def strip(chain: list[int], k0: int, k1: int) -> None:
            for a, c in zip(chain[:-1], chain[1:], strict=True):
                for k in range(k0, k1):
                    faces.append((v(a, k), v(c, k), v(c, k + 1)))
                    faces.append((v(a, k), v(c, k + 1), v(a, k + 1)))

        def cap(poly: list[int], k: int) -> None:
            for tri in _ear_clip(pts2[poly]):
                faces.append(tuple(v(poly[j], k) for j in tri))

        strip(i_in, 1, nl - 2)                       # inner surface across the inner width
        strip(i_out, 0, nl - 1)                      # outer surface across the full width
        strip([i_in[0], i_out[0]], 0, nl - 1)        # lip bevel face
        strip([i_in[-1], i_out[-1]], 0, nl - 1)      # top edge of the back
        strip(i_str, 0, 1)                           # top edges of the side plates
        strip(i_str, nl - 2, nl - 1)
        cap(poly_full, 0)
        cap(poly_full, nl - 1)
        cap(poly_in, 1)
        cap(poly_in, nl - 2)
        return np.asarray(verts, dtype=float), np.asarray(faces, dtype=np.int64)

    def _teeth_meshes(self) -> list:
        import trimesh

        d = self.design
        t = d.plate_thickness
        tip = self.cutting_edge
        w = self._tooth_width()
        pitch = d.inner_width / d.teeth_count
        out = []
        for i in range(d.teeth_count):
            yc = -0.5 * d.inner_width + pitch * (i + 0.5)
            # wedge: rear face 2t high straddling the lip, edge at the tooth point
            x0, x1 = tip[0] - 0.5 * d.tooth_length, tip[0] + d.tooth_length
            prof = [(x0, tip[1] - t), (x1, tip[1] - 0.5 * t), (x0, tip[1] + t)]
            v = [(x, yc + s * 0.5 * w, z) for s in (-1, 1) for (x, z) in prof]
            f = [(0, 1, 2), (3, 5, 4), (0, 3, 4), (0, 4, 1), (1, 4, 5), (1, 5, 2), (2, 5, 3), (2, 3, 0)]
            m = trimesh.Trimesh(v, _orient_outward(np.asarray(v), np.asarray(f)), process=True)
            out.append(m)
        return out

    def export_stl(self, path: str | Path, resolution: str = "coarse") -> Path:
        """Write the mesh as binary STL [m, body frame]; returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.mesh(resolution).export(path, file_type="stl")
        return path

    def summary(self) -> BucketSummary:
        """Capacities [m^3], width [m], mass [kg] and CG [m]; ``.to_dict()`` for a plain dict."""
        cap = self.capacity
        return BucketSummary(
            struck_capacity_m3=cap.struck_m3,
            heaped_capacity_m3=cap.heaped_m3,
            strike_length_m=cap.strike_length_m,
            inner_width_m=self.design.inner_width,
            floor_length_m=self.design.floor_length,
            shell_mass_kg=self.shell_mass,
            shell_cg_xz_m=tuple(self.shell_cg.tolist()),
        )


def _orient_outward(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Make the winding of a closed triangle mesh consistent (breadth-first over shared edges)
    and outward (positive enclosed volume). Written here because trimesh needs networkx for it."""
    faces = np.array(faces, dtype=np.int64)
    edge_faces: dict[tuple[int, int], list[int]] = {}
    for fi, (a, b, c) in enumerate(faces):
        for e in ((a, b), (b, c), (c, a)):
            edge_faces.setdefault((min(e), max(e)), []).append(fi)
    seen = np.zeros(len(faces), dtype=bool)
    for start in range(len(faces)):
        if seen[start]:
            continue
        seen[start] = True
        queue = [start]
        while queue:
            fi = queue.pop()
            a, b, c = faces[fi]
            for e in ((a, b), (b, c), (c, a)):
                for nb in edge_faces[(min(e), max(e))]:
                    if nb == fi or seen[nb]:
                        continue
                    fa, fb, fc = faces[nb]
                    # a consistent neighbour traverses the shared edge the other way round
                    if (e[0], e[1]) in ((fa, fb), (fb, fc), (fc, fa)):
                        faces[nb] = faces[nb][::-1]
                    seen[nb] = True
                    queue.append(nb)
    tri = verts[faces]
    signed = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0
    return faces if signed > 0 else faces[:, ::-1].copy()


def _refine_pair(inner: np.ndarray, outer: np.ndarray, max_edge: float) -> tuple[np.ndarray, np.ndarray]:
    """Split long segments of the inner/outer profiles together (same split counts)."""
    new_i, new_o = [inner[0]], [outer[0]]
    for k in range(len(inner) - 1):
        seg = max(np.linalg.norm(inner[k + 1] - inner[k]), np.linalg.norm(outer[k + 1] - outer[k]))
        n = max(1, int(math.ceil(seg / max_edge)))
        for j in range(1, n + 1):
            s = j / n
            new_i.append(inner[k] + s * (inner[k + 1] - inner[k]))
            new_o.append(outer[k] + s * (outer[k + 1] - outer[k]))
    return np.array(new_i), np.array(new_o)


def fit_to_capacity(design: BucketDesign, target_heaped_m3: float, inner_width: float | None = None,
                    *, keep_floor_length: bool = False) -> BucketDesign:
    """Scale a bucket design to a target heaped (rated) capacity [m^3] and inner width [m].

    The width is set to ``inner_width`` (if given); then the profile dimensions are scaled
    by one factor (all lengths, or all but the floor length when ``keep_floor_length``,
    so the paper's bucket depth L1 stays) found by Brent's method. Plate thickness and
    teeth are not scaled.
    """
    from scipy.optimize import brentq

    check_range("target_heaped_m3", target_heaped_m3, gt=0, unit="m^3")
    base = design.model_copy(update={"inner_width": inner_width}) if inner_width is not None else design
    names = ["back_wall_height", "heel_radius", "spill_guard_height", "side_plate_cutback",
             "hinge_above_floor", "hinge_behind_corner"]
    if not keep_floor_length:
        names.append("floor_length")

    def scaled(f: float) -> BucketDesign:
        return base.model_copy(update={n: getattr(base, n) * f for n in names})

    def resid(f: float) -> float:
        return Bucket(scaled(f)).capacity.heaped_m3 - target_heaped_m3

    def safe(f: float) -> float | None:
        try:
            return resid(f)
        except (ValueError, InputError):  # the scaled profile is no longer a valid bucket
            return None

    # bracket the root by stepping the scale factor from 1 (keeps every design valid)
    r1 = safe(1.0)
    if r1 is None:
        raise InputError(field="design", value="base", allowed="a valid bucket design to scale")
    step = 1.1 if r1 < 0 else 1 / 1.1
    lo, hi, r_hi = 1.0, 1.0, r1
    for _ in range(60):
        lo, hi = hi, hi * step
        r_hi = safe(hi)
        if r_hi is None or not (0.05 < hi < 20):
            raise InputError(field="target_heaped_m3", value=target_heaped_m3,
                             allowed="not reachable by scaling this design (profile becomes invalid)")
        if (r_hi > 0) != (r1 > 0):
            break
    f = brentq(resid, min(lo, hi), max(lo, hi), xtol=1e-12)
    return BucketDesign.model_validate(scaled(f).model_dump())
