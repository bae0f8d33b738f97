"""A pile of calibrated material for the shoveling simulation, built and cached on disk.

The pile is made the way DEM users make theirs (EDEM and LIGGGHTS tutorials; Coetzee & Els,
J. Terramech. 46 (2009) 217-227): a container between a floor and a back wall is filled with
a random loose packing, the packing settles under gravity, the face is cut (material above
the face line is removed: a bank of given face angle, or a heap whose face stands at the
material's own angle of repose) and the pile comes to rest again, stopping on a
kinetic-energy threshold.

World frame (the one of :mod:`wheelloader.bucket.trajectory`): ``x`` forward (the loader
drives towards +x into the face), ``y`` left, ``z`` up, ground at ``z = 0``. The pile's toe
(foot of the face) is at ``x = 0``; the crest at ``x = height / tan(face_angle)``; the back
wall at ``x = crest + depth_behind_crest``.

Width: a periodic slice of width ``w`` across ``y`` (``y`` in ``[-w/2, w/2]``), or the full
width with side walls at ``y = +-width/2``.

Coarse graining (Thakur, Ooi et al., Granular Matter 18 (2016) 4; Feng & Owen, Comput. Part.
Mech. 1 (2014) 159-168): the particles of the material file are scaled by the factor ``s``
(every sphere radius times ``s``), the calibrated contact coefficients are kept. The
Hertz-Mindlin law with restitution, Coulomb friction and a rolling-friction coefficient has
no length scale of its own (stiffness grows with sqrt(R* d_n), damping follows from the
restitution, the rolling torque from mu_r R F_n), so bulk friction, density and repose are
unchanged to first order while the count falls by s^3; the time step follows the Rayleigh
time of the coarse spheres (proportional to s). Units: SI throughout.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from ..config import ConfigModel, quantity, read_yaml, validate_mapping
from ..errors import InputError
from ..results import Result

__all__ = [
    "PileSpec",
    "Pile",
    "build_pile",
    "load_pile_spec",
    "pile_key",
    "material_for_scale",
    "default_pile_spec",
    "place_pile",
    "add_pile_walls",
    "PILE_FORMAT",
]

#: Version of the cached pile layout; part of the cache key.
PILE_FORMAT = "wheelloader-pile-1"
#: Solid fraction the container is filled for before the cut (above any settled ore's, so the
#: settled packing stands above the cut height).
_FILL_SOLID_FRACTION = 0.66


class PileSpec(ConfigModel):
    """What makes a pile (the ``pile:`` block of a YAML file; SI units).

    ``shape``: ``heap`` (face at the material's angle of repose: the calibrated target when
    the material file carries one, else ``face_angle_deg``) or ``bank`` (``face_angle_deg``).
    ``slice_width`` [m]: periodic slice across the width; ``None`` with ``full_width`` gives
    a pile with side walls. ``scale``: coarse-graining factor of the particle size.
    """

    material: str | None = Field(None, description="bulk-material YAML file (path)")
    shape: Literal["heap", "bank"] = "heap"
    height: float = quantity(1.0, unit="m", gt=0.05, le=10.0, description="pile height above ground")
    face_angle_deg: float = quantity(
        38.0, unit="deg", gt=10.0, lt=80.0, description="face angle from horizontal (bank; heap fallback)"
    )
    depth_behind_crest: float = quantity(
        0.8, unit="m", ge=0.0, le=20.0, description="length of the level top behind the crest"
    )
    slice_width: float | None = quantity(
        0.3, unit="m", gt=0.0, le=20.0, description="periodic slice width (None: full width)"
    )
    full_width: float | None = quantity(
        None, unit="m", gt=0.0, le=20.0, description="pile width between side walls (full-width mode)"
    )
    scale: float = quantity(5.0, unit="1", ge=1.0, le=20.0, description="coarse-graining factor s")
    ground: Literal["steel", "material"] = Field(
        "material",
        description="ground contact law: the material's wall (steel) coefficients, or "
        "particle-particle coefficients (a ground of the same material)",
    )
    seed: int = Field(1, ge=0, description="seed of the random packing")
    ke_threshold: float = quantity(
        1e-6,
        unit="J/kg",
        gt=0.0,
        le=1.0,
        description="settled when the kinetic energy per unit mass falls below",
    )
    max_settle_time: float = quantity(
        3.0, unit="s", gt=0.0, le=60.0, description="longest settling time of each settling stage"
    )
    max_particles: int = Field(400_000, ge=1, le=5_000_000, description="refuse piles with more particles")

    @model_validator(mode="after")
    def _width(self) -> PileSpec:
        if (self.slice_width is None) == (self.full_width is None):
            raise ValueError("give exactly one of slice_width (periodic slice) or full_width (side walls)")
        return self

    @property
    def periodic(self) -> bool:
        """True for a periodic slice."""
        return self.slice_width is not None

    @property
    def width(self) -> float:
        """Width of the simulated pile across y [m]."""
        return float(self.slice_width if self.slice_width is not None else self.full_width)


def load_pile_spec(path: str | Path) -> PileSpec:
    """Read a pile YAML (the fields of :class:`PileSpec` at top level or under ``pile:``)."""
    path = Path(path)
    raw = read_yaml(path)
    if raw is None:
        raise InputError(f"{path}: file is empty")
    if isinstance(raw, dict) and set(raw) == {"pile"}:
        raw = raw["pile"]
    return validate_mapping(PileSpec, raw, source=str(path))


def material_for_scale(material: Any, scale: float) -> Any:
    """The bulk material with its particles scaled by the coarse-graining factor ``scale``."""
    data = material.model_dump()
    data["particle"]["sphere_radius_m"] = float(material.particle.sphere_radius_m) * float(scale)
    return type(material).model_validate(data)


def _engine_version() -> str:
    """Version stamp of the DEM engine: the package version and a hash of the kernel sources."""
    import wheelloader

    from ..dem import _cache

    h = hashlib.sha256(str(getattr(wheelloader, "__version__", "0")).encode())
    h.update(Path(__file__).read_bytes())  # the pile-building code itself
    h.update(_cache.kernel_digest().encode())
    return h.hexdigest()[:16]


def code_version() -> str:
    """Stamp of the code a shoveling run depends on: the package version, the sources of the
    pass (pile, path, simulate, measure), of the simulator and the material file model, of
    ``wheelloader.bucket`` and its catalog data, of ``wheelloader.dem`` and the kernels' digest.
    Sweep jobs of shovel passes carry it, so changed code does not reuse stale runs."""
    import wheelloader

    from ..dem import _cache

    h = hashlib.sha256(str(getattr(wheelloader, "__version__", "0")).encode())
    pkg = Path(__file__).parent.parent
    # what a pass imports: the shovel run itself, the simulator, the material, the bucket and
    # its catalog data, and the engine (its kernels by their digest below); not the table,
    # the demo or the analytic model, which only read results
    sources = [pkg / "shovel" / f for f in ("pile.py", "path.py", "simulate.py", "measure.py")]
    sources += [pkg / "calibration" / f for f in ("mechanical.py", "curves.py", "material.py")]
    sources += sorted((pkg / "bucket").glob("*.py")) + sorted((pkg / "data" / "bucket").glob("*"))
    sources += sorted((pkg / "dem").glob("*.py"))
    for src in (p for p in sources if p.is_file()):
        h.update(src.name.encode())
        h.update(src.read_bytes())
    h.update(_cache.kernel_digest().encode())
    return h.hexdigest()[:16]


def pile_key(spec: PileSpec, material: Any) -> str:
    """Cache key: a hash of the pile spec, the material, the cache format and the engine version."""
    payload = {
        "format": PILE_FORMAT,
        "spec": spec.model_dump(exclude={"material"}),
        # the bucket interaction acts only on the bucket: one pile serves every value of it
        "material": material.model_dump(exclude={"description", "calibrated", "bucket", "bucket_calibrated"}),
        "engine": _engine_version(),
        # a heap's face follows the calibrated repose angle, which "calibrated" records
        "face_target_deg": _face_angle_target(spec, material)[0],
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()[:20]


@dataclass(frozen=True)
class Pile(Result):
    """A settled pile: the particles and what was measured on it (SI units, angles in degrees).

    ``positions`` (n,3) [m] centres of mass, ``orientations`` (n,4) w-x-y-z, ``scales`` (n,)
    size factors of the (coarse) template, ``masses`` (n,) [kg]; ``toe_x``, ``crest_x``,
    ``back_x`` [m]; ``bulk_density`` [kg/m^3] measured in the interior, ``face_angle_deg``
    fitted to the settled face, ``height`` [m] of the settled top, ``particle_length`` [m]
    (largest extent of the largest particle), ``sphere_radius_min`` [m].
    """

    spec: PileSpec
    material: Any
    key: str
    positions: np.ndarray
    orientations: np.ndarray
    scales: np.ndarray
    masses: np.ndarray
    toe_x: float
    crest_x: float
    back_x: float
    height: float
    bulk_density: float
    face_angle_deg: float
    target_face_angle_deg: float
    particle_count: int
    sphere_count: int
    particle_length: float
    sphere_radius_min: float
    settle_time: float
    wall_time: float
    from_cache: bool = False
    notes: tuple[str, ...] = field(default=())

    _dict_exclude = ("spec", "material", "positions", "orientations", "scales", "masses")

    @property
    def width(self) -> float:
        """Simulated width across y [m]."""
        return self.spec.width

    @property
    def total_mass(self) -> float:
        """Mass of the pile [kg]."""
        return float(self.masses.sum())

    def material_for_run(self) -> Any:
        """The bulk material at the pile's particle size (coarse-grained by ``spec.scale``)."""
        return material_for_scale(self.material, self.spec.scale)

    def surface_height(self, x: Any) -> np.ndarray:
        """Height [m] of the undisturbed pile surface at world x [m] (toe at 0, face, level top)."""
        x = np.asarray(x, dtype=float)
        tan = math.tan(math.radians(self.face_angle_deg))
        return np.clip(np.minimum(x * tan, self.height), 0.0, None) * (x <= self.back_x)

    def save(self, path: str | Path) -> Path:
        """Write the pile as ``.npz`` (arrays) with its summary as JSON metadata."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = self.to_dict()
        meta["spec"] = self.spec.model_dump()
        meta["material"] = self.material.model_dump()
        tmp = path.with_name(f"{path.name}.{os.getpid()}.part.npz")  # workers may build one pile at once
        np.savez_compressed(
            tmp,
            positions=self.positions,
            orientations=self.orientations,
            scales=self.scales,
            masses=self.masses,
            meta=np.array(json.dumps(meta)),
        )
        tmp.replace(path)  # never a half-written cache entry
        return path

    @classmethod
    def load(cls, path: str | Path) -> Pile:
        """Read a pile written by :meth:`save`."""
        from ..calibration.material import BulkMaterial

        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                arrays = {k: np.array(z[k]) for k in ("positions", "orientations", "scales", "masses")}
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"{path}: not a pile file ({type(exc).__name__}: {exc})") from None
        spec = PileSpec.model_validate(meta.pop("spec"))
        material = BulkMaterial.model_validate(meta.pop("material"))
        meta["notes"] = tuple(meta.get("notes", ()))
        meta["from_cache"] = True
        return cls(spec=spec, material=material, **arrays, **meta)


# ============================================================================ building
def _face_angle_target(spec: PileSpec, material: Any) -> tuple[float, str | None]:
    if spec.shape == "bank":
        return spec.face_angle_deg, None
    rec = getattr(material, "calibrated", None)
    if rec is not None and "repose_angle_deg" in rec.targets:
        return float(rec.targets["repose_angle_deg"]), None
    note = (
        f"heap face at {spec.face_angle_deg:g} deg: the material file carries no calibrated "
        "repose angle (calibrate it with `wheelloader calibrate bulk`)"
    )
    return spec.face_angle_deg, note


def _new_simulation(spec: PileSpec, material: Any, lo: np.ndarray, hi: np.ndarray, threads: int | None):
    # a settled packing copied into a new simulation carries its contact overlaps (a few % of
    # the radius under the pile's weight): they are equilibrium overlaps, not insertion errors
    from .. import dem

    objs = material.dem_objects()
    sim = dem.Simulation(
        dem.Box(lo, hi, periodic=(False, spec.periodic, False)),
        seed=spec.seed,
        threads=threads,
        failure_dir=None,
        overlap_tolerance=0.25,
    )
    ore, steel = objs["material"], objs["wall_material"]
    sim.set_interaction(ore, ore, objs["interaction"])
    sim.set_interaction(ore, steel, objs["wall_interaction"])
    return sim, objs


def add_pile_walls(sim: Any, spec: PileSpec, objs: dict[str, Any], back_x: float) -> None:
    """Ground plane at z = 0, back wall at ``back_x`` [m], side walls in full-width mode."""
    ground_mat = objs["material"] if spec.ground == "material" else objs["wall_material"]
    sim.add_plane((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), ground_mat, name="ground")
    sim.add_plane((back_x, 0.0, 0.0), (-1.0, 0.0, 0.0), objs["wall_material"], name="back_wall")
    if not spec.periodic:
        half = 0.5 * spec.width
        sim.add_plane((0.0, -half, 0.0), (0.0, 1.0, 0.0), objs["wall_material"], name="side_right")
        sim.add_plane((0.0, half, 0.0), (0.0, -1.0, 0.0), objs["wall_material"], name="side_left")


def _template_extent(template: Any) -> float:
    """Largest extent [m] of the template at scale 1 (sphere: diameter)."""
    if template is None:
        return 2.0
    off = np.asarray(template.offsets)
    rad = np.asarray(template.radii)
    ext = 0.0
    for i in range(len(rad)):
        for j in range(len(rad)):
            ext = max(ext, float(np.linalg.norm(off[i] - off[j]) + rad[i] + rad[j]))
    return ext


def _surface_profile(x: np.ndarray, top: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Top of the particles (95th percentile of z + extent) in each x bin [m]; NaN if empty."""
    out = np.full(len(edges) - 1, np.nan)
    idx = np.digitize(x, edges) - 1
    for k in range(len(edges) - 1):
        sel = idx == k
        if np.count_nonzero(sel) >= 3:
            out[k] = float(np.percentile(top[sel], 95))
    return out


def _measure(sim: Any, spec: PileSpec, toe_x: float, back_x: float, length: float) -> dict[str, float]:
    """Settled height, face angle and interior bulk density of the pile."""
    pos = sim.particles.positions
    mass = sim.particles.masses
    sph = sim.spheres.positions
    top = sph[:, 2] + sim.spheres.radii
    edges = np.arange(toe_x, back_x + 1e-9, max(length, 1e-3))
    prof = _surface_profile(sph[:, 0], top, edges)
    centres = 0.5 * (edges[1:] + edges[:-1])
    ok = np.isfinite(prof)
    height = float(np.nanmax(prof)) if np.any(ok) else 0.0
    # face: bins whose top lies between 15 % and 85 % of the height, fitted by least squares
    face = ok & (prof > 0.15 * height) & (prof < 0.85 * height) & (centres < back_x - length)
    angle = float("nan")
    if np.count_nonzero(face) >= 3:
        slope = np.polyfit(centres[face], prof[face], 1)[0]
        angle = math.degrees(math.atan(abs(slope)))
    # interior: one particle length inside the walls and below the surface line fitted above
    # (toe, face, level top); the volume of that region integrated on a fine x grid
    tan = math.tan(math.radians(angle if math.isfinite(angle) else 45.0))
    ylo, yhi = float(sim.domain.lo[1]), float(sim.domain.hi[1])
    if not spec.periodic:
        ylo, yhi = ylo + length, yhi - length

    def ceiling(x: np.ndarray) -> np.ndarray:
        return np.minimum((x - toe_x) * tan, height) - length

    xs = np.linspace(toe_x + length, back_x - length, 400)
    area = float(np.sum(np.clip(ceiling(xs) - length, 0.0, None)) * (xs[1] - xs[0]))
    sel = (
        (pos[:, 0] > xs[0])
        & (pos[:, 0] < xs[-1])
        & (pos[:, 2] > length)
        & (pos[:, 2] < ceiling(pos[:, 0]))
        & (pos[:, 1] > ylo)
        & (pos[:, 1] < yhi)
    )
    vol = area * (yhi - ylo)
    dens = float(mass[sel].sum() / vol) if vol > 0 else float("nan")
    return {"height": height, "face_angle_deg": angle, "bulk_density": dens}


def _check_spec(spec: PileSpec, material: Any, length: float) -> None:
    """InputError for a slice narrower or a pile lower than 4 particle lengths ``length`` [m]."""
    sizes = [("pile.height", spec.height, "")]
    if spec.periodic:
        sizes.insert(
            0, ("pile.slice_width", spec.width, " (narrower slices lock the particles across the period)")
        )
    for name, size, why in sizes:
        if size < 4.0 * length:
            raise InputError(
                field=name,
                value=size,
                allowed=f"at least 4 particle lengths = {4 * length:.4g} m at scale {spec.scale:g}{why}",
            )


def build_pile(
    spec: PileSpec,
    material: Any,
    *,
    cache_dir: str | Path | None = None,
    threads: int | None = None,
    progress: bool = False,
) -> Pile:
    """Fill, settle, cut the face and settle again (see the module doc); cached by :func:`pile_key`.

    ``material`` is a :class:`~wheelloader.calibration.BulkMaterial` at its own particle size
    (the pile scales it by ``spec.scale``). With ``cache_dir`` a pile with the same key is
    read back instead of rebuilt (carrying ``material``, whose bucket section the key leaves
    out). Raises InputError for a pile too narrow or too low for its
    particles, or one with more than ``spec.max_particles`` particles.
    """

    key = pile_key(spec, material)
    cache = Path(cache_dir) / f"pile-{key}.npz" if cache_dir is not None else None
    if cache is not None and cache.exists():
        # the key leaves out what the pile does not depend on (the bucket interaction, the
        # records): the pile returned carries the caller's material, not the builder's
        return dataclasses.replace(Pile.load(cache), material=material)
    t0 = time.perf_counter()
    coarse = material_for_scale(material, spec.scale)
    target_angle, note = _face_angle_target(spec, material)
    tan = math.tan(math.radians(target_angle))
    toe_x = 0.0
    crest_x = spec.height / tan
    back_x = crest_x + spec.depth_behind_crest
    half = 0.5 * spec.width
    template = coarse.dem_objects()["template"]
    r = coarse.particle.sphere_radius_m
    length = (_template_extent(template) if template is not None else 2.0 * r) * coarse.particle.scale_high
    _check_spec(spec, material, length)
    # container: level fill from the toe to the back wall, cut to the bank's shape afterwards
    fill_height = spec.height * 1.08 + length
    unit_volume = template.volume if template is not None else 4.0 / 3.0 * math.pi * r**3
    mean_vol = unit_volume * _mean_cube(coarse)
    count = _fill_count(spec, _FILL_SOLID_FRACTION * (back_x - toe_x) * spec.width * fill_height, mean_vol)
    box = (np.array([toe_x - 0.5, -half, -0.05]), np.array([back_x + 0.5, half, 3.2 * fill_height + 0.5]))
    side = 0 if spec.periodic else 0.5 * length
    region = (
        (toe_x + 0.5 * length, -half + side, 0.5 * length),
        (back_x - 0.5 * length, half - side, 3.0 * fill_height),
    )
    m_mean = float(coarse.material.density_kg_m3) * mean_vol
    settle = dict(ke_threshold_per_particle=spec.ke_threshold * m_mean, check_interval=0.05)
    sim, st1 = _filled_container(
        spec, coarse, template, count, box, region, toe_x, back_x, settle, threads, progress
    )
    settled_top = _measure(sim, spec, toe_x, back_x, length)["height"]
    notes = [note] if note else []
    if settled_top < spec.height:
        notes.append(
            f"the settled fill stood at {settled_top:.3g} m, below the requested height "
            f"{spec.height:g} m: the pile is lower"
        )
    # cut: keep what lies below the bank line (face from the toe, level top at the height)
    pos = sim.particles.positions
    keep = np.nonzero(pos[:, 2] <= np.minimum((pos[:, 0] - toe_x) * tan, spec.height))[0]
    sim2, objs2 = _new_simulation(spec, coarse, box[0], box[1], threads)
    add_pile_walls(sim2, spec, objs2, back_x)
    _copy_particles(sim, sim2, keep, template, objs2["material"])
    st2 = sim2.settle(spec.max_settle_time, **settle, progress=progress)
    meas = _measure(sim2, spec, toe_x, back_x, length)
    if not (st1.settled and st2.settled):
        notes.append("the pile did not reach the kinetic-energy threshold within max_settle_time")
    # trim the runout: particles that rolled out in front of the toe would lie under the
    # bucket's floor at its start (they are on the ground; nothing rests on them)
    front = sim2.particles.positions[:, 0] >= toe_x
    if not np.all(front):
        notes.append(
            f"{int(np.count_nonzero(~front))} particles that ran out in front of the toe were removed"
        )
    pile = Pile(
        spec=spec,
        material=material,
        key=key,
        toe_x=toe_x,
        crest_x=crest_x,
        back_x=back_x,
        height=meas["height"],
        bulk_density=meas["bulk_density"],
        face_angle_deg=meas["face_angle_deg"],
        target_face_angle_deg=target_angle,
        particle_length=length,
        settle_time=st1.time + st2.time,
        wall_time=time.perf_counter() - t0,
        notes=tuple(notes),
        **_particles_kept(sim2, front),
    )
    if cache is not None:
        pile.save(cache)
    return pile


def _fill_count(spec: PileSpec, solid_volume: float, mean_volume: float) -> int:
    """Particles of mean volume ``mean_volume`` [m^3] in ``solid_volume`` [m^3]; InputError
    above ``spec.max_particles``."""
    count = int(round(solid_volume / mean_volume))
    if count > spec.max_particles:
        raise InputError(
            field="pile",
            value=f"{count} particles",
            allowed=f"at most max_particles = {spec.max_particles}: raise pile.scale "
            f"(now {spec.scale:g}) or shrink the pile",
        )
    return count


def _filled_container(
    spec: PileSpec,
    coarse: Any,
    template: Any,
    count: int,
    box: tuple[np.ndarray, np.ndarray],
    region: tuple[tuple, tuple],
    toe_x: float,
    back_x: float,
    settle: dict[str, float],
    threads: int | None,
    progress: bool,
) -> tuple[Any, Any]:
    """The container (ground, back wall, a temporary front wall at ``toe_x`` [m]) filled with
    ``count`` particles in the ``region`` box and settled: the simulation and its settle status."""
    sim, objs = _new_simulation(spec, coarse, box[0], box[1], threads)
    add_pile_walls(sim, spec, objs, back_x)
    # the toe side needs a temporary wall while the box fills
    sim.add_plane((toe_x, 0.0, 0.0), (1.0, 0.0, 0.0), objs["wall_material"], name="front_wall")
    # fill in rounds: a random loose packing holds ~20 % solid, so the container is filled,
    # settled briefly and topped up until the count is in
    placed = 0
    for _round in range(6):
        placed += _fill_round(sim, coarse, objs, template, count - placed, *region, spec.seed + _round)
        if placed >= count:
            break
        sim.settle(0.5, **settle)
    return sim, sim.settle(spec.max_settle_time, **settle, progress=progress)


def _particles_kept(sim: Any, keep: np.ndarray) -> dict[str, Any]:
    """The :class:`Pile` fields of the particles ``keep`` (a mask) of the settled ``sim``."""
    n_sph = sim.spheres.radii.shape[0] // max(len(sim.particles), 1)
    n = int(np.count_nonzero(keep))
    return dict(
        positions=sim.particles.positions[keep],
        orientations=sim.particles.orientations[keep],
        scales=_scales(sim)[keep],
        masses=sim.particles.masses[keep],
        particle_count=n,
        sphere_count=n * int(n_sph),
        sphere_radius_min=float(sim.spheres.radii.min()),
    )


def _fill_round(
    sim: Any,
    coarse: Any,
    objs: dict[str, Any],
    template: Any,
    count: int,
    region_lo: tuple,
    region_hi: tuple,
    seed: int,
) -> int:
    """Fill up to ``count`` particles above what is already there; returns how many were placed."""
    import warnings

    from .. import dem

    zs = sim.spheres.positions[:, 2] + sim.spheres.radii if len(sim.particles) else np.zeros(1)
    lo = (region_lo[0], region_lo[1], max(region_lo[2], float(np.percentile(zs, 99))))
    if lo[2] >= region_hi[2] - 1e-6:
        return 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # a full region is expected: topped up next round
        if template is not None:
            ids = sim.fill(
                dem.BoxRegion(lo, region_hi),
                count=count,
                template=template,
                material=objs["material"],
                size_distribution=objs["size_distribution"],
                seed=seed,
            )
        else:  # plain spheres: the size distribution is one of radii
            p, r = coarse.particle, coarse.particle.sphere_radius_m
            radius = dem.Uniform(r * p.scale_low, r * p.scale_high) if p.scale_high > p.scale_low else r
            ids = sim.fill(
                dem.BoxRegion(lo, region_hi), count=count, radius=radius, material=objs["material"], seed=seed
            )
    return int(len(ids))


def _mean_cube(material: Any) -> float:
    lo, hi = material.particle.scale_low, material.particle.scale_high
    return (hi**4 - lo**4) / (4 * (hi - lo)) if hi > lo else lo**3


def _scales(sim: Any) -> np.ndarray:
    """Clump scale factors, or the radii [m] of plain spheres (one sphere per particle)."""
    if not sim.templates:
        return np.asarray(sim.spheres.radii, dtype=float)
    return np.asarray(sim.particles.scales, dtype=float)


def _copy_particles(src: Any, dst: Any, ids: np.ndarray, template: Any, material: Any) -> None:
    """Copy particles ``ids`` (rows of ``src.particles``) into ``dst`` at rest."""
    pos = src.particles.positions[ids]
    if template is None:
        dst.add_spheres(pos, src.spheres.radii[ids], material)
    else:
        dst.add_clumps(
            template, pos, material, orientations=src.particles.orientations[ids], scale=_scales(src)[ids]
        )


def place_pile(sim: Any, pile: Pile) -> None:
    """Add the pile's particles (at rest) to ``sim``; the material must be set up already."""
    objs = material_for_scale(pile.material, pile.spec.scale).dem_objects()
    template = objs["template"]
    if template is None:
        r = pile.scales  # plain spheres keep their radius in ``scales``
        sim.add_spheres(pile.positions, r, objs["material"])
    else:
        sim.add_clumps(
            template, pile.positions, objs["material"], orientations=pile.orientations, scale=pile.scales
        )


def default_pile_spec(machine: Any, material: Any, *, full: bool = False, scale: float = 5.0) -> PileSpec:
    """The pile a class's standard pass runs in (SI units): a heap high enough to bury the
    bucket at the insertion depth L = k L1 (height 1.15 L tan(face), at most 3 m), long
    enough behind the crest for the bucket (0.8 m beyond L: the crowd swings the cutting edge
    forward), a periodic slice of 0.3 m or four particle lengths if wider (or, with
    ``full``, the bucket width plus side plates and six particle lengths each side)."""
    from .path import PassSpec

    angle = _face_angle_target(PileSpec(slice_width=0.3), material)[0]
    tan = math.tan(math.radians(angle))
    depth = PassSpec().k_insertion * machine.bucket_depth
    height = round(min(round(1.15 * depth * tan / 0.05) * 0.05, 3.0), 3)
    crest = height / tan
    behind = max(0.8, depth + 0.8 - crest)
    length = 3.4 * material.particle.sphere_radius_m * scale * material.particle.scale_high
    # at least 0.3 m and four particle lengths (the narrowest slice the pile accepts)
    width = dict(
        slice_width=round(max(0.3, math.ceil(4.0 * length / 0.05 - 1e-9) * 0.05), 3), full_width=None
    )
    if full:
        b = machine.config.bucket
        width = dict(
            slice_width=None, full_width=round(b.inner_width + 2 * b.plate_thickness + 12 * length, 2)
        )
    return PileSpec(height=height, depth_behind_crest=round(behind, 2), scale=scale, **width)
