"""The shoveling simulation: the bucket driven on its path into the pile, measured (SI units).

:func:`simulate` sets up one DEM run (:mod:`wheelloader.dem`) with the pile's particles, the
ground and back wall, and the bucket as a moving mesh wall whose force sensor takes the
torque about the hinge pin; it checks the case before the first step (guards against the
failures DEM users report in bucket runs) and returns a :class:`ShovelResult`.

Definitions (the averaging is needed because mesh forces are sums of particle impacts):

* shovel force F_s(t) = -F_x, the component of the material's force on the bucket that
  opposes travel, for the full bucket width; smoothed by a centred moving average over
  ``window`` seconds (default 0.1 s: the bucket travels 0.06 m at 0.6 m/s, about one coarse
  particle length (0.075-0.094 m at s = 4-5), which averages out single-particle impacts;
  the force rises over ~2 s, so the window lowers a peak by a few per cent at most);
* vertical force F_v(t) = F_z (positive up), torque about the hinge pin M(t) (world axes);
* insertion depth: travel of the cutting edge beyond the pile's toe;
* payload: mass whose centre lies in the bucket's heaped region; fill factor = payload /
  (bulk density x ISO 7546 heaped capacity);
* lift- and tilt-cylinder forces and pressures from the linkage statics
  (:func:`wheelloader.bucket.cylinder_history`) with the smoothed bucket wrench and the
  weights of bucket and linkage.

Slice mode: forces of a periodic slice of width w are scaled by B / w and the side plates'
share is added by the earth-pressure rule of :func:`wheelloader.shovel.measure.side_plate_load`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..results import Result
from .measure import payload_mass, peak, plate_points, side_plate_load, smooth, to_body_xz, to_world_xz
from .path import (
    BucketPath,
    PassSpec,
    Trajectory,
    bucket_path,
    full_mesh,
    payload_polygon,
    plate_section,
    slice_mesh,
    standard_pass,
)
from .pile import Pile, add_pile_walls, place_pile

__all__ = [
    "start_clearance",
    "steps_per_wall_impact",
    "ShovelResult",
    "ShovelSummary",
    "ShovelCase",
    "simulate",
    "prepare_case",
    "assemble",
    "check_case",
    "SERIES_COLUMNS",
]

SERIES_COLUMNS = (
    "time_s",
    "travel_m",
    "lift_stroke_m",
    "tilt_stroke_m",
    "insertion_depth_m",
    "bucket_angle_rad",
    "fx_N",
    "fy_N",
    "fz_N",
    "mx_Nm",
    "my_Nm",
    "mz_Nm",
    "shovel_force_raw_N",
    "shovel_force_N",
    "vertical_force_N",
    "hinge_torque_Nm",
    "side_plate_force_N",
    "payload_kg",
    "lift_force_N",
    "tilt_force_N",
    "lift_pressure_Pa",
    "tilt_pressure_Pa",
)
"""Columns of the time-series table ``timeseries.csv`` / ``.parquet`` (SI units, as named)."""

#: What slice mode is known to miss (docs/validation-shovel.md, "Slice against full width").
SLICE_NOTE = (
    "slice mode: forces are the slice's times B / w plus the side plates' earth-pressure share; "
    "on the 3 t bucket at s = 6 this read 22-23 % below the full-width pass (payload 5-6 % above)"
)
#: Smallest plate thickness over the smallest sphere radius: a sphere whose overlap with one
#: plate surface reached the thickness would meet the other surface (tunnelling).
MIN_PLATE_TO_RADIUS = 0.25
#: Height of the cutting edge above the ground over the smallest sphere radius. The bottom
#: layer of the pile rests with its centres one radius up: an edge below them scoops it onto
#: the floor, one above them drives it under the lip bevel against the ground (the "particles
#: trapped between bucket and ground" failure). The plate below the edge then lies under the
#: ground plane, which particles cannot enter, as the ground's own material would be.
EDGE_HEIGHT_TO_RADIUS = 0.3
#: Fewest time steps a Hertz impact of the smallest sphere on the moving bucket may last (the
#: EDEM guidance: at least 6, better 10 steps per contact; Altair EDEM help, "Selecting a time
#: step"): the fast-wall guard.
MIN_STEPS_PER_IMPACT = 6


def steps_per_wall_impact(pile: Pile, speed: float, dt: float) -> float:
    """Steps of a Hertz impact T_H (:func:`wheelloader.dem.contact.hertz_contact_time`) of the
    pile's smallest sphere on the steel bucket at ``speed`` [m/s], with step ``dt`` [s]."""
    from ..dem.contact import effective_youngs_modulus, hertz_contact_time

    objs = pile.material_for_run().dem_objects()
    ore, steel = objs["material"], objs["wall_material"]
    r = pile.sphere_radius_min
    e_star = effective_youngs_modulus(
        ore.youngs_modulus, ore.poisson_ratio, steel.youngs_modulus, steel.poisson_ratio
    )
    mass = ore.density * 4.0 / 3.0 * math.pi * r**3
    return hertz_contact_time(mass, r, e_star, max(speed, 1e-6)) / dt


@dataclass(frozen=True)
class ShovelSummary(Result):
    """The figures of one pass (SI units; ``*_deg`` in degrees). Forces are full-width."""

    machine: str
    mode: str
    scale: float
    slice_width_m: float | None
    bucket_width_m: float
    peak_shovel_force_N: float
    peak_time_s: float
    peak_insertion_depth_m: float
    peak_vertical_force_N: float
    peak_hinge_torque_Nm: float
    max_insertion_depth_m: float
    payload_kg: float
    fill_factor: float
    heaped_capacity_m3: float
    peak_lift_force_N: float
    peak_tilt_force_N: float
    peak_lift_pressure_Pa: float
    peak_tilt_pressure_Pa: float
    peak_lift_time_s: float
    peak_tilt_time_s: float
    cylinder_peak_lag_s: float
    window_s: float
    particles: int
    spheres: int
    steps: int
    dt_s: float
    simulated_time_s: float
    wall_time_s: float
    particle_steps_per_s: float
    removed: int
    trapped_max: int
    pile_from_cache: bool
    pile_wall_time_s: float
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class ShovelResult(Result):
    """A shoveling pass: ``summary`` (:class:`ShovelSummary`), ``series`` (dict of the
    :data:`SERIES_COLUMNS` arrays), the ``pile``, the bucket ``path``, the trajectory and the
    final particle state (``final_positions`` (n,3) [m] and ``final_radii`` (n,) [m] of the
    spheres) for the side-view snapshot."""

    summary: ShovelSummary
    series: dict[str, np.ndarray]
    pile: Pile
    path: BucketPath
    trajectory: Trajectory
    final_positions: np.ndarray = field(repr=False)
    final_radii: np.ndarray = field(repr=False)
    bucket_outline: np.ndarray = field(repr=False)

    _dict_exclude = (
        "series",
        "pile",
        "path",
        "trajectory",
        "final_positions",
        "final_radii",
        "bucket_outline",
    )


class _Probe:
    """A reporter that samples the payload, trapped particles and speeds every ``every`` steps."""

    def __init__(
        self,
        every: int,
        path: BucketPath,
        t_offset: float,
        polygon: Any,
        half_width: float | None,
        floor_z: float,
        tip_x: float,
        heel_x: float,
    ) -> None:
        self.every_steps = max(1, int(every))
        self.path = path
        self.t_offset = t_offset
        self.polygon = polygon
        self.half_width = half_width
        self.floor_z, self.tip_x, self.heel_x = floor_z, tip_x, heel_x
        self.time: list[float] = []
        self.payload: list[float] = []
        self.trapped: list[int] = []

    def due(self, step: int, time: float) -> bool:
        return int(step) % self.every_steps == 0

    def write(self, sim: Any) -> None:
        t = sim.time - self.t_offset
        p = self.path
        hx = float(np.interp(t, p.time, p.position[:, 0]))
        hz = float(np.interp(t, p.time, p.position[:, 2]))
        ang = float(np.interp(t, p.time, p.bucket_angle))
        pos = sim.particles.positions
        self.time.append(t)
        self.payload.append(
            payload_mass(
                pos, sim.particles.masses, np.array([hx, 0.0, hz]), ang, self.polygon, self.half_width
            )
        )
        # trapped: spheres touching the outer floor from below, between heel and tip, while
        # resting on the ground (squeezed between bucket and ground)
        sph = sim.spheres.positions
        rad = sim.spheres.radii
        body = to_body_xz(sph, np.array([hx, 0.0, hz]), ang)
        xb, zb = body[:, 0], body[:, 1]
        under = (
            (xb > self.heel_x)
            & (xb < self.tip_x)
            & (zb < self.floor_z)
            & (zb > self.floor_z - 1.5 * rad)
            & (sph[:, 2] < 1.5 * rad)
        )
        if self.half_width is not None:
            under &= np.abs(sph[:, 1]) < self.half_width
        self.trapped.append(int(np.count_nonzero(under)))


def check_case(machine: Any, pile: Pile, path: BucketPath, dt: float, slice_mode: bool) -> None:
    """Refuse a case before any DEM step: the path never reaching the pile, a pile too short
    for the bucket or too small for the insertion depth, a plate too thin for the particles,
    a bucket too fast for the step. InputError names the field, value and what is allowed."""
    ins = float(path.insertion.max())
    if ins <= 0.0:
        raise InputError(
            field="trajectory",
            value=f"cutting edge reaches x = {path.tip[:, 0].max():.4g} m",
            allowed=f"the bucket path must reach the pile's toe at x = {pile.toe_x:g} m",
        )
    room = pile.back_x - 2.0 * pile.particle_length
    if path.tip[:, 0].max() > room:
        raise InputError(
            field="pile.depth_behind_crest",
            value=pile.spec.depth_behind_crest,
            allowed=f"a pile long enough for the bucket: its cutting edge reaches x = "
            f"{path.tip[:, 0].max():.4g} m, the back wall stands at {pile.back_x:.4g} m "
            "(needs two particle lengths of material behind the edge)",
        )
    if pile.height < 0.25 * ins:
        raise InputError(
            field="pile.height",
            value=pile.height,
            allowed=f"a pile at least a quarter of the insertion depth high ({0.25 * ins:.3g} m)",
        )
    t = machine.config.bucket.plate_thickness
    if t < MIN_PLATE_TO_RADIUS * pile.sphere_radius_min:
        raise InputError(
            field="bucket.plate_thickness",
            value=t,
            allowed=f">= {MIN_PLATE_TO_RADIUS:g} x the smallest sphere radius "
            f"({MIN_PLATE_TO_RADIUS * pile.sphere_radius_min:.4g} m): a thinner plate "
            "lets particles tunnel through it",
        )
    if slice_mode and pile.spec.slice_width is None:
        raise InputError(
            field="pile.slice_width", value=None, allowed="slice mode needs a periodic-slice pile"
        )
    if not slice_mode:
        need = machine.config.bucket.inner_width + 2 * t + 4 * pile.particle_length
        if pile.spec.full_width is None or pile.spec.full_width < need:
            raise InputError(
                field="pile.full_width",
                value=pile.spec.full_width,
                allowed=f">= bucket width + plates + 4 particle lengths = {need:.4g} m",
            )
    # the fastest bucket point: the hinge's speed plus the turn rate times the cutting edge's reach
    speed = float(np.max(np.linalg.norm(np.diff(path.position, axis=0), axis=1) / np.diff(path.time)))
    reach = float(np.linalg.norm(machine.bucket.cutting_edge))
    speed += float(np.max(np.abs(np.diff(path.bucket_angle)) / np.diff(path.time))) * reach
    steps = steps_per_wall_impact(pile, speed, dt)
    if steps < MIN_STEPS_PER_IMPACT:
        raise InputError(
            field="trajectory",
            value=f"bucket speed {speed:.3g} m/s",
            allowed=f"a Hertz impact of the smallest sphere on the bucket at that speed lasts {steps:.3g} "
            f"steps; at least {MIN_STEPS_PER_IMPACT} are needed (EDEM time-step guidance): slow the pass or "
            "coarsen the particles",
        )


@dataclass(frozen=True)
class ShovelCase:
    """One pass set up for an engine: the bucket ``path`` in the world, the mesh ``vertices``
    (n,3) [m] and ``faces`` (body frame), the domain ``box_lo``/``box_hi`` (3,) [m], the time
    step ``dt`` [s] (0.2 Rayleigh times of the smallest sphere), ``relax_time`` [s] before the
    bucket moves, ``edge_height`` [m] and ``slice_mode``."""

    path: BucketPath
    vertices: np.ndarray
    faces: np.ndarray
    box_lo: np.ndarray
    box_hi: np.ndarray
    dt: float
    relax_time: float
    edge_height: float
    slice_mode: bool

    def shifted_path(self) -> BucketPath:
        """The path on the simulation clock (its time plus ``relax_time``)."""
        p = self.path
        return BucketPath(
            p.time + self.relax_time,
            p.position,
            p.quaternion,
            p.bucket_angle,
            p.tip,
            p.insertion,
            p.start_x,
            p.z_shift,
        )


def prepare_case(
    machine: Any,
    pile: Pile,
    trajectory: Trajectory,
    pass_spec: PassSpec,
    *,
    relax_time: float = 0.05,
    dt_fraction: float = 0.2,
    bucket_mesh: tuple[np.ndarray, np.ndarray] | None = None,
) -> ShovelCase:
    """Place the bucket, size the domain and the step, and check the case (:func:`check_case`)
    before any engine runs it. ``bucket_mesh`` (vertices (n,3) [m], faces (m,3)) replaces the
    class's bucket by a user's mesh in the body frame (origin at the hinge pin, x along the
    floor to the cutting edge, y along the pin); full-width piles only."""
    from ..dem.contact import rayleigh_time

    slice_mode = pile.spec.slice_width is not None
    clearance = (
        pass_spec.edge_height
        if pass_spec.edge_height is not None
        else EDGE_HEIGHT_TO_RADIUS * pile.sphere_radius_min
    )
    if not 0.0 <= clearance < pile.sphere_radius_min:
        raise InputError(
            field="pass.edge_height",
            value=clearance,
            allowed=f"in [0, {pile.sphere_radius_min:.4g}) m, below the smallest sphere radius: a "
            "cutting edge higher above the ground lets the bottom layer wedge under the lip "
            "(particles trapped between bucket and ground)",
        )
    path = bucket_path(machine, trajectory, toe_x=pile.toe_x, gap=pass_spec.gap, edge_height=clearance)
    bucket = machine.bucket
    m = pile.material_for_run()
    dt = dt_fraction * rayleigh_time(
        pile.sphere_radius_min,
        m.material.density_kg_m3,
        m.material.shear_modulus_pa,
        m.material.poisson_ratio,
    )
    check_case(machine, pile, path, dt, slice_mode)
    body_pts = np.vstack([bucket.inner_profile, bucket._section["outer"]])
    ext = float(np.max(np.linalg.norm(body_pts, axis=1)))
    half = 0.5 * pile.width
    x_lo = float(path.position[:, 0].min()) - ext - 0.2
    z_hi = max(float(path.position[:, 2].max()) + ext + 0.5, 2.5 * pile.height)
    if bucket_mesh is not None:
        if slice_mode:
            raise InputError(
                field="bucket mesh",
                value="a user's mesh",
                allowed="a full-width pile (--full-width): a periodic slice needs the class's section",
            )
        verts, faces = (np.asarray(bucket_mesh[0], dtype=float), np.asarray(bucket_mesh[1], dtype=np.int64))
    elif slice_mode:
        # clump spheres stick out of the period (their bodies are wrapped, not each sphere):
        # the section reaches a particle length beyond it; plain spheres wrap one by one and
        # the section spans the period exactly (as LIGGGHTS needs its mesh inside the box)
        margin = pile.particle_length if pile.material.particle.shape != "sphere" else 0.0
        verts, faces = slice_mesh(bucket, -half - margin, half + margin)
    else:
        verts, faces = full_mesh(bucket)
    _check_start_clear(pile, verts, faces, path)
    return ShovelCase(
        path,
        verts,
        faces,
        np.array([x_lo, -half, -0.05]),
        np.array([pile.back_x + 0.2, half, z_hi]),
        dt,
        relax_time,
        clearance,
        slice_mode,
    )


def start_clearance(pass_spec: PassSpec, pile: Pile) -> PassSpec:
    """The pass with its start gap [m] widened to 0.75 particle lengths if it is narrower: the
    cutting edge must start clear of the toe's particles."""
    import dataclasses

    gap = max(pass_spec.gap, 0.75 * pile.particle_length)
    return pass_spec if gap == pass_spec.gap else dataclasses.replace(pass_spec, gap=gap)


def _check_start_clear(pile: Pile, verts: np.ndarray, faces: np.ndarray, path: BucketPath) -> None:
    """Refuse a bucket that starts inside the pile (particles overlapping the mesh explode)."""
    from ..dem.mesh import mesh_candidates, transform_points

    world = transform_points(verts, path.position[0], path.quaternion[0])
    tris = np.ascontiguousarray(world[faces])
    r_max = 0.5 * pile.particle_length  # a clump's spheres lie within half its length of its centre
    offsets, _ = mesh_candidates(
        np.ascontiguousarray(pile.positions), np.full(len(pile.positions), r_max), tris, 0.0
    )
    hits = int(np.count_nonzero(np.diff(offsets)))
    if hits:
        raise InputError(
            field="trajectory",
            value=f"{hits} particles touch the bucket at t = 0",
            allowed="a start pose clear of the pile (particles overlapping the bucket at insertion "
            "explode): start the path further back",
        )


def _pass_simulation(
    pile: Pile,
    case: ShovelCase,
    *,
    threads: int | None,
    failure_dir: Any,
    sensor_every: int,
    motion: Any = None,
) -> tuple[Any, Any]:
    """The DEM run of a pass before its first step: the domain, the particle-particle,
    particle-wall and particle-bucket interactions, the pile's walls and particles, the time
    step and the bucket mesh on ``motion`` (default: the case's path; torque about the hinge
    pin, the body origin). Returns the simulation and the bucket's wall."""
    from .. import dem

    objs = pile.material_for_run().dem_objects()
    sim = dem.Simulation(
        dem.Box(case.box_lo, case.box_hi, periodic=(False, case.slice_mode, False)),
        seed=pile.spec.seed,
        threads=threads,
        failure_dir=failure_dir,
        overlap_tolerance=0.25,
        sensor_every=sensor_every,
    )
    ore, steel, bucket_steel = objs["material"], objs["wall_material"], objs["bucket_material"]
    sim.set_interaction(ore, ore, objs["interaction"])
    sim.set_interaction(ore, steel, objs["wall_interaction"])
    sim.set_interaction(ore, bucket_steel, objs["bucket_interaction"])
    add_pile_walls(sim, pile.spec, objs, pile.back_x)
    place_pile(sim, pile)
    sim.dt = case.dt
    wall = sim.add_mesh(
        case.vertices,
        case.faces,
        bucket_steel,
        name="bucket",
        motion=case.shifted_path().motion() if motion is None else motion,
        reference_point=(0, 0, 0),
    )
    return sim, wall


def _payload_probe(machine: Any, case: ShovelCase, probe_interval: float, path: Any = None) -> _Probe:
    """The reporter sampling the payload and the trapped spheres every ``probe_interval`` [s],
    reading the bucket's pose from ``path`` (default: the case's)."""
    from matplotlib.path import Path as MplPath

    bucket = machine.bucket
    return _Probe(
        max(1, int(round(probe_interval / case.dt))),
        case.path if path is None else path,
        case.relax_time,
        MplPath(payload_polygon(bucket)),
        None if case.slice_mode else 0.5 * machine.config.bucket.inner_width,
        bucket.outer_floor_z,
        float(bucket.cutting_edge[0]),
        float(bucket._profile["corner"][0]),
    )


def simulate(
    machine: Any,
    pile: Pile,
    trajectory: Trajectory | None = None,
    *,
    pass_spec: PassSpec | None = None,
    window: float = 0.1,
    vtk_dir: Any = None,
    vtk_every: float = 0.1,
    threads: int | None = None,
    progress: bool = True,
    relax_time: float = 0.05,
    sensor_every: int = 10,
    probe_interval: float = 0.02,
    bucket_mesh: tuple[np.ndarray, np.ndarray] | None = None,
) -> ShovelResult:
    """Drive ``machine``'s bucket on ``trajectory`` (default: the standard pass) into ``pile``.

    Slice or full width follows the pile (``pile.spec.slice_width`` / ``full_width``). ``window``
    [s] of the shovel-force average; ``vtk_dir`` writes ParaView frames every ``vtk_every`` [s];
    ``relax_time`` [s] lets the copied pile re-form its contacts before the bucket moves;
    ``bucket_mesh`` a user's bucket (see :func:`prepare_case`). Returns a
    :class:`ShovelResult` (forces for the full bucket width).
    """
    t_wall = time.perf_counter()
    pass_spec = start_clearance(pass_spec or PassSpec(), pile)
    trajectory = trajectory if trajectory is not None else standard_pass(machine, pass_spec)
    case = prepare_case(machine, pile, trajectory, pass_spec, relax_time=relax_time, bucket_mesh=bucket_mesh)
    sim, wall = _pass_simulation(pile, case, threads=threads, failure_dir=vtk_dir, sensor_every=sensor_every)
    probe = _attach_reporters(sim, machine, case, probe_interval, vtk_dir, vtk_every)
    steps0 = sim.step_count
    sim.run(relax_time, progress=False)
    wall.history.clear()
    sim.run(trajectory.duration, progress=progress)
    return finish_pass(machine, pile, case, trajectory, sim, wall, probe, steps0, t_wall, window)


def _attach_reporters(
    sim: Any,
    machine: Any,
    case: ShovelCase,
    probe_interval: float,
    vtk_dir: Any,
    vtk_every: float,
    *,
    prefix: str = "shovel",
    path: Any = None,
) -> _Probe:
    """Attach the payload probe (reading the bucket pose from ``path``, default the case's) and,
    with ``vtk_dir``, the ParaView writer every ``vtk_every`` [s]; returns the probe."""
    from .. import dem

    probe = _payload_probe(machine, case, probe_interval, path=path)
    sim.add_writer(probe)
    if vtk_dir is not None:
        sim.add_writer(dem.VTKWriter(vtk_dir, every_time=vtk_every, prefix=prefix))
    return probe


def finish_pass(
    machine: Any,
    pile: Pile,
    case: ShovelCase,
    trajectory: Trajectory,
    sim: Any,
    wall: Any,
    probe: _Probe,
    steps0: int,
    t_wall: float,
    window: float,
) -> ShovelResult:
    """The :class:`ShovelResult` of a pass run in ``sim`` (:func:`assemble` of its bucket sensor
    and payload probe, with the engine's counts since step ``steps0`` and wall clock ``t_wall``)."""
    h = wall.history
    run = {
        "particles": len(sim.particles),
        "spheres": int(sim.spheres.radii.shape[0]),
        "steps": int(sim.step_count - steps0),
        "wall_time_s": time.perf_counter() - t_wall,
        "removed": int(sim.removed_count),
        "trapped_max": int(max(probe.trapped)) if probe.trapped else 0,
    }
    return assemble(
        machine,
        pile,
        case,
        trajectory,
        h.time - case.relax_time,
        h.force,
        h.torque,
        np.asarray(probe.time),
        np.asarray(probe.payload),
        run,
        window=window,
        final_positions=sim.spheres.positions,
        final_radii=sim.spheres.radii,
    )


def assemble(
    machine: Any,
    pile: Pile,
    case: ShovelCase,
    trajectory: Trajectory,
    time_s: np.ndarray,
    force: np.ndarray,
    torque: np.ndarray,
    payload_time: np.ndarray,
    payload: np.ndarray,
    run: dict[str, Any],
    *,
    window: float,
    final_positions: np.ndarray,
    final_radii: np.ndarray,
) -> ShovelResult:
    """Turn an engine's bucket sensor (``time_s`` (k,) [s] on the pass clock, ``force`` (k,3)
    [N], ``torque`` (k,3) [N m] about the hinge pin, world axes, for the simulated width) and
    payload samples [kg] into a :class:`ShovelResult` (full-width forces, smoothing, side
    plates, cylinder statics, peaks). ``run`` holds the engine's counts: particles, spheres,
    steps, wall_time_s, removed, trapped_max."""
    from ..bucket import cylinder_history

    path = case.path
    keep = time_s >= 0.0
    t, F, M = time_s[keep], force[keep], torque[keep]
    if t.size < 2:
        raise InputError(
            field="trajectory", value=f"{t.size} force samples", allowed="a pass of at least 2 samples"
        )
    factor = machine.bucket_width / pile.width if case.slice_mode else 1.0
    F_full, M_full, side = _full_width_wrench(machine, pile, path, t, F * factor, M * factor, case.slice_mode)
    n_win = max(1, int(round(window / max(float(np.median(np.diff(t))), 1e-12))))
    Fs = np.column_stack([smooth(F_full[:, k], n_win) for k in range(3)])
    Ms = np.column_stack([smooth(M_full[:, k], n_win) for k in range(3)])
    at = trajectory.at(t)
    cyl = cylinder_history(machine, t, at["lift_stroke"], at["tilt_stroke"], Fs, Ms)
    has_payload = payload_time.size > 0
    pay = np.interp(t, payload_time, payload * factor) if has_payload else np.full(len(t), np.nan)
    series = {
        "time_s": t,
        "travel_m": at["travel"],
        "lift_stroke_m": at["lift_stroke"],
        "tilt_stroke_m": at["tilt_stroke"],
        "insertion_depth_m": np.interp(t, path.time, path.insertion),
        "bucket_angle_rad": np.interp(t, path.time, path.bucket_angle),
        "fx_N": F_full[:, 0],
        "fy_N": F_full[:, 1],
        "fz_N": F_full[:, 2],
        "mx_Nm": M_full[:, 0],
        "my_Nm": M_full[:, 1],
        "mz_Nm": M_full[:, 2],
        "shovel_force_raw_N": -F_full[:, 0],
        "shovel_force_N": -Fs[:, 0],
        "vertical_force_N": Fs[:, 2],
        "hinge_torque_Nm": -Ms[:, 1],
        "side_plate_force_N": side,
        "payload_kg": pay,
        "lift_force_N": cyl["lift_force_N"],
        "tilt_force_N": cyl["tilt_force_N"],
        "lift_pressure_Pa": cyl["lift_pressure_Pa"],
        "tilt_pressure_Pa": cyl["tilt_pressure_Pa"],
    }
    final_payload = float(np.mean(payload[-3:]) * factor) if has_payload else float("nan")
    bucket = machine.bucket
    end_angle = float(path.bucket_angle[-1])
    outline_world = to_world_xz(plate_section(bucket), path.position[-1, 0], path.position[-1, 2], end_angle)
    return ShovelResult(
        summary=_summary(machine, pile, case, trajectory, series, final_payload, run, window),
        series=series,
        pile=pile,
        path=path,
        trajectory=trajectory,
        final_positions=final_positions,
        final_radii=final_radii,
        bucket_outline=outline_world,
    )


def _full_width_wrench(
    machine: Any, pile: Pile, path: BucketPath, t: np.ndarray, F: np.ndarray, M: np.ndarray, slice_mode: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Force (k,3) [N] and torque (k,3) [N m] already scaled to the bucket width, with the
    side plates' share added in slice mode (:func:`_side_plates`; changed in place), and
    the side plates' shovel force (k,) [N] (zero in full-width mode)."""
    side = np.zeros(len(t))
    if slice_mode:
        sf, sm = _side_plates(machine, pile, path, t)
        F[:, 0] += sf[:, 0]
        F[:, 2] += sf[:, 1]
        M[:, 1] -= sm  # planar counter-clockwise moment m is -M_y
        side = -sf[:, 0]
    return F, M, side


def _summary(
    machine: Any,
    pile: Pile,
    case: ShovelCase,
    trajectory: Trajectory,
    series: dict[str, np.ndarray],
    final_payload: float,
    run: dict[str, Any],
    window: float,
) -> ShovelSummary:
    """The figures of a pass from its ``series`` (:data:`SERIES_COLUMNS`), the payload at the
    end [kg] and the engine's counts ``run`` (see :func:`assemble`)."""
    t, insertion = series["time_s"], series["insertion_depth_m"]
    fpk, ipk = peak(series["shovel_force_N"])
    _, ilift = peak(np.abs(series["lift_force_N"]))
    _, itilt = peak(np.abs(series["tilt_force_N"]))
    lag = min(abs(t[ilift] - t[ipk]), abs(t[itilt] - t[ipk]))
    heaped = machine.bucket.capacity.heaped_m3
    notes = list(pile.notes)
    if case.slice_mode:
        notes.append(SLICE_NOTE)
    if run.get("trapped_max"):
        notes.append(
            f"up to {run['trapped_max']} spheres were caught under the bucket floor (cutting edge "
            f"{case.edge_height:.3g} m above ground)"
        )
    wall_time = float(run["wall_time_s"])
    return ShovelSummary(
        machine=machine.name,
        mode="slice" if case.slice_mode else "full",
        scale=pile.spec.scale,
        slice_width_m=pile.spec.slice_width,
        bucket_width_m=machine.bucket_width,
        peak_shovel_force_N=fpk,
        peak_time_s=float(t[ipk]),
        peak_insertion_depth_m=float(insertion[ipk]),
        peak_vertical_force_N=float(np.max(np.abs(series["vertical_force_N"]))),
        peak_hinge_torque_Nm=float(np.max(np.abs(series["hinge_torque_Nm"]))),
        max_insertion_depth_m=float(insertion.max()),
        payload_kg=final_payload,
        fill_factor=final_payload / (pile.bulk_density * heaped)
        if math.isfinite(pile.bulk_density)
        else math.nan,
        heaped_capacity_m3=heaped,
        peak_lift_force_N=float(np.max(np.abs(series["lift_force_N"]))),
        peak_tilt_force_N=float(np.max(np.abs(series["tilt_force_N"]))),
        peak_lift_pressure_Pa=float(np.max(np.abs(series["lift_pressure_Pa"]))),
        peak_tilt_pressure_Pa=float(np.max(np.abs(series["tilt_pressure_Pa"]))),
        peak_lift_time_s=float(t[ilift]),
        peak_tilt_time_s=float(t[itilt]),
        cylinder_peak_lag_s=float(lag),
        window_s=float(window),
        particles=int(run["particles"]),
        spheres=int(run["spheres"]),
        steps=int(run["steps"]),
        dt_s=case.dt,
        simulated_time_s=float(case.relax_time + trajectory.duration),
        wall_time_s=wall_time,
        particle_steps_per_s=run["spheres"] * run["steps"] / max(wall_time, 1e-9),
        removed=int(run.get("removed", 0)),
        trapped_max=int(run.get("trapped_max", 0)),
        pile_from_cache=pile.from_cache,
        pile_wall_time_s=pile.wall_time,
        notes=tuple(notes),
    )


class SidePlates:
    """The side plates' earth-pressure load in slice mode
    (:func:`~wheelloader.shovel.measure.side_plate_load`) at given bucket poses."""

    def __init__(self, machine: Any, pile: Pile) -> None:
        bucket = machine.bucket
        outline = np.vstack([bucket._section["inner"], bucket.strike_line(8)[::-1][1:-1]])
        self.points, self.area = plate_points(outline, max(0.02, 0.02 * machine.bucket_depth))
        self.edge = bucket.strike_line(32)
        self.edge_ds = float(np.linalg.norm(self.edge[1] - self.edge[0]))
        self.thickness = machine.config.bucket.plate_thickness
        self.surface = pile.surface_height
        self.density = pile.bulk_density if math.isfinite(pile.bulk_density) else 0.0
        self.phi = pile.face_angle_deg if math.isfinite(pile.face_angle_deg) else pile.target_face_angle_deg
        self.mu_w = float(pile.material.bucket_interaction().static_friction)

    def load(
        self, hinge_x: np.ndarray, hinge_z: np.ndarray, angle: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Force (T,2) [N] (world x, z) and moment (T,) [N m] (x-z view, counter-clockwise) on
        both plates at the poses (T,) ``dt`` [s] apart: hinge pin position [m], bucket angle [rad]."""
        return side_plate_load(
            self.points, self.area, self.edge, self.edge_ds, self.thickness, hinge_x, hinge_z, angle,
            self.surface, self.density, self.phi, self.mu_w, dt,
        )  # fmt: skip


def _side_plates(machine: Any, pile: Pile, path: BucketPath, t: np.ndarray):
    """Side-plate load (T,2) [N] and planar moment (T,) [N m] at times ``t`` (slice mode)."""
    # samples of the pose at a coarse rate (the rule is smooth): every 20 ms
    tt = np.arange(0.0, path.time[-1] + 1e-9, 0.02)
    hx = np.interp(tt, path.time, path.position[:, 0])
    hz = np.interp(tt, path.time, path.position[:, 2])
    ang = np.interp(tt, path.time, path.bucket_angle)
    f, m = SidePlates(machine, pile).load(hx, hz, ang, 0.02)
    return (np.column_stack([np.interp(t, tt, f[:, 0]), np.interp(t, tt, f[:, 1])]), np.interp(t, tt, m))
