"""The shoveling simulation: the bucket driven on its path into the pile, measured (SI units).

:func:`simulate` sets up one DEM run (:mod:`wheelloader.dem`) with the pile's particles, the
ground and back wall, and the bucket as a moving mesh wall whose force sensor takes the
torque about the hinge pin; it checks the case before the first step (guards against the
failures DEM users report in bucket runs) and returns a :class:`ShovelResult`.

Definitions (the averaging is needed because mesh forces are sums of particle impacts):

* shovel force F_s(t) = -F_x, the component of the material's force on the bucket that
  opposes travel, for the full bucket width; smoothed by a centred moving average over
  ``window`` seconds (default 0.1 s: a particle length at the insertion speed, ~0.12 m at
  0.6 m/s for s = 4 ore, which removes single-impact spikes; the force rises over ~2 s, so
  the window shifts the peak by under 3 %);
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
from .measure import payload_mass, peak, plate_points, side_plate_load, smooth
from .path import (
    BucketPath,
    PassSpec,
    Trajectory,
    bucket_path,
    full_mesh,
    payload_polygon,
    slice_mesh,
    standard_pass,
)
from .pile import Pile, add_pile_walls, material_for_scale, place_pile

__all__ = ["ShovelResult", "ShovelSummary", "simulate", "check_case", "SERIES_COLUMNS"]

#: Columns of the time-series table (SI units).
SERIES_COLUMNS = (
    "time_s", "travel_m", "lift_stroke_m", "tilt_stroke_m", "insertion_depth_m", "bucket_angle_rad",
    "fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm", "shovel_force_raw_N", "shovel_force_N",
    "vertical_force_N", "hinge_torque_Nm", "side_plate_force_N", "payload_kg",
    "lift_force_N", "tilt_force_N", "lift_pressure_Pa", "tilt_pressure_Pa",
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
#: Largest bucket displacement per step over the smallest sphere radius (fast-wall guard).
MAX_WALL_STEP_TO_RADIUS = 0.02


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

    _dict_exclude = ("series", "pile", "path", "trajectory", "final_positions", "final_radii",
                     "bucket_outline")


class _Probe:
    """A reporter that samples the payload, trapped particles and speeds every ``every`` steps."""

    def __init__(self, every: int, path: BucketPath, t_offset: float, polygon: Any, half_width: float | None,
                 floor_z: float, tip_x: float, heel_x: float) -> None:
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
        self.payload.append(payload_mass(pos, sim.particles.masses, np.array([hx, 0.0, hz]), ang,
                                         self.polygon, self.half_width))
        # trapped: sphere centres under the outer floor of the bucket, between heel and tip
        c, s = math.cos(ang), math.sin(ang)
        sph = sim.spheres.positions
        d = sph - np.array([hx, 0.0, hz])
        xb = c * d[:, 0] + s * d[:, 2]
        zb = -s * d[:, 0] + c * d[:, 2]
        under = (xb > self.heel_x) & (xb < self.tip_x) & (zb < self.floor_z)
        if self.half_width is not None:
            under &= np.abs(d[:, 1]) < self.half_width
        self.trapped.append(int(np.count_nonzero(under)))


def check_case(machine: Any, pile: Pile, path: BucketPath, dt: float, slice_mode: bool) -> None:
    """Refuse a case before any DEM step: the path never reaching the pile, a pile too short
    for the bucket or too small for the insertion depth, a plate too thin for the particles,
    a bucket too fast for the step. InputError names the field, value and what is allowed."""
    ins = float(path.insertion.max())
    if ins <= 0.0:
        raise InputError(field="trajectory", value=f"cutting edge reaches x = {path.tip[:, 0].max():.4g} m",
                         allowed=f"the bucket path must reach the pile's toe at x = {pile.toe_x:g} m")
    room = pile.back_x - 2.0 * pile.particle_length
    if path.tip[:, 0].max() > room:
        raise InputError(field="pile.depth_behind_crest", value=pile.spec.depth_behind_crest,
                         allowed=f"a pile long enough for the bucket: its cutting edge reaches x = "
                                 f"{path.tip[:, 0].max():.4g} m, the back wall stands at {pile.back_x:.4g} m "
                                 "(needs two particle lengths of material behind the edge)")
    if pile.height < 0.25 * ins:
        raise InputError(field="pile.height", value=pile.height,
                         allowed=f"a pile at least a quarter of the insertion depth high ({0.25 * ins:.3g} m)")
    t = machine.config.bucket.plate_thickness
    if t < MIN_PLATE_TO_RADIUS * pile.sphere_radius_min:
        raise InputError(field="bucket.plate_thickness", value=t,
                         allowed=f">= {MIN_PLATE_TO_RADIUS:g} x the smallest sphere radius "
                                 f"({MIN_PLATE_TO_RADIUS * pile.sphere_radius_min:.4g} m): a thinner plate "
                                 "lets particles tunnel through it")
    if slice_mode and pile.spec.slice_width is None:
        raise InputError(field="pile.slice_width", value=None, allowed="slice mode needs a periodic-slice pile")
    if not slice_mode:
        need = machine.config.bucket.inner_width + 2 * t + 4 * pile.particle_length
        if pile.spec.full_width is None or pile.spec.full_width < need:
            raise InputError(field="pile.full_width", value=pile.spec.full_width,
                             allowed=f">= bucket width + plates + 4 particle lengths = {need:.4g} m")
    step = np.max(np.linalg.norm(np.diff(path.position, axis=0), axis=1) / np.diff(path.time)) * dt
    reach = float(np.linalg.norm(machine.bucket.cutting_edge))
    step += float(np.max(np.abs(np.diff(path.bucket_angle)) / np.diff(path.time))) * dt * reach
    if step > MAX_WALL_STEP_TO_RADIUS * pile.sphere_radius_min:
        raise InputError(field="trajectory", value=f"{step:.3g} m per step",
                         allowed=f"the bucket may move at most {MAX_WALL_STEP_TO_RADIUS:g} x the smallest "
                                 f"sphere radius per step ({MAX_WALL_STEP_TO_RADIUS * pile.sphere_radius_min:.3g} m):"
                                 " slow the pass or coarsen the particles")


def simulate(machine: Any, pile: Pile, trajectory: Trajectory | None = None, *,
             pass_spec: PassSpec | None = None, window: float = 0.1, vtk_dir: Any = None,
             vtk_every: float = 0.1, threads: int | None = None, progress: bool = True,
             relax_time: float = 0.05, sensor_every: int = 10, probe_interval: float = 0.02) -> ShovelResult:
    """Drive ``machine``'s bucket on ``trajectory`` (default: the standard pass) into ``pile``.

    Slice or full width follows the pile (``pile.spec.slice_width`` / ``full_width``). ``window``
    [s] of the shovel-force average; ``vtk_dir`` writes ParaView frames every ``vtk_every`` [s];
    ``relax_time`` [s] lets the copied pile re-form its contacts before the bucket moves.
    Returns a :class:`ShovelResult` (forces for the full bucket width).
    """
    from matplotlib.path import Path as MplPath

    from .. import dem
    from ..bucket import cylinder_history

    t_wall = time.perf_counter()
    pass_spec = pass_spec or PassSpec()
    slice_mode = pile.spec.slice_width is not None
    trajectory = trajectory if trajectory is not None else standard_pass(machine, pass_spec)
    clearance = (pass_spec.edge_height if pass_spec.edge_height is not None
                 else EDGE_HEIGHT_TO_RADIUS * pile.sphere_radius_min)
    if not 0.0 <= clearance < pile.sphere_radius_min:
        raise InputError(field="pass.edge_height", value=clearance,
                         allowed=f"in [0, {pile.sphere_radius_min:.4g}) m, below the smallest sphere radius: a "
                                 "cutting edge higher above the ground lets the bottom layer wedge under the lip "
                                 "(particles trapped between bucket and ground)")
    path = bucket_path(machine, trajectory, toe_x=pile.toe_x, gap=pass_spec.gap, edge_height=clearance)
    bucket = machine.bucket
    B = machine.bucket_width
    coarse = material_for_scale(pile.material, pile.spec.scale)
    objs = coarse.dem_objects()
    # domain: from behind the bucket's start to the back wall, ground to above the highest pose
    body_pts = np.vstack([bucket.inner_profile, bucket._section["outer"]])
    ext = float(np.max(np.linalg.norm(body_pts, axis=1)))
    x_lo = float(path.position[:, 0].min()) - ext - 0.2
    z_hi = float(path.position[:, 2].max()) + ext + 0.5
    half = 0.5 * pile.width
    sim = dem.Simulation(dem.Box((x_lo, -half, -0.05), (pile.back_x + 0.2, half, max(z_hi, 2.5 * pile.height)),
                                 periodic=(False, slice_mode, False)),
                         seed=pile.spec.seed, threads=threads, failure_dir=vtk_dir, overlap_tolerance=0.25,
                         sensor_every=sensor_every)
    ore, steel = objs["material"], objs["wall_material"]
    sim.set_interaction(ore, ore, objs["interaction"])
    sim.set_interaction(ore, steel, objs["wall_interaction"])
    add_pile_walls(sim, pile.spec, objs, pile.back_x)
    place_pile(sim, pile)
    dt = sim.dt_fraction * sim.rayleigh_time()
    sim.dt = dt
    check_case(machine, pile, path, dt, slice_mode)
    if slice_mode:
        margin = pile.particle_length
        verts, faces = slice_mesh(bucket, -half - margin, half + margin)
    else:
        verts, faces = full_mesh(bucket)
    shifted = BucketPath(path.time + relax_time, path.position, path.quaternion, path.bucket_angle, path.tip,
                         path.insertion, path.start_x, path.z_shift)
    wall = sim.add_mesh(verts, faces, steel, name="bucket", motion=shifted.motion(), reference_point=(0, 0, 0))
    polygon = MplPath(payload_polygon(bucket))
    floor_z = bucket.outer_floor_z
    heel_x = float(bucket._profile["corner"][0])
    probe = _Probe(max(1, int(round(probe_interval / dt))), path, relax_time, polygon,
                   None if slice_mode else 0.5 * machine.config.bucket.inner_width,
                   floor_z, float(bucket.cutting_edge[0]), heel_x)
    sim.add_writer(probe)
    if vtk_dir is not None:
        sim.add_writer(dem.VTKWriter(vtk_dir, every_time=vtk_every, prefix="shovel"))
    duration = relax_time + trajectory.duration
    steps0 = sim.step_count
    sim.run(relax_time, progress=False)
    wall.history.clear()
    sim.run(trajectory.duration, progress=progress)
    steps = sim.step_count - steps0
    wall_run = time.perf_counter() - t_wall

    # ---------------------------------------------------------------- series
    h = wall.history
    t = h.time - relax_time
    keep = t >= 0.0
    t, F, M = t[keep], h.force[keep], h.torque[keep]
    at = trajectory.at(t)
    angle = np.interp(t, path.time, path.bucket_angle)
    insertion = np.interp(t, path.time, path.insertion)
    factor = B / pile.width if slice_mode else 1.0
    F_full, M_full = F * factor, M * factor
    side = np.zeros(len(t))
    notes = list(pile.notes)
    if slice_mode:
        sf, sm = _side_plates(machine, pile, path, t, objs)
        F_full[:, 0] += sf[:, 0]
        F_full[:, 2] += sf[:, 1]
        M_full[:, 1] -= sm  # planar counter-clockwise moment m is -M_y
        side = -sf[:, 0]
    n_win = max(1, int(round(window / max(np.median(np.diff(t)), 1e-12)))) if len(t) > 1 else 1
    Fs, Ms = np.column_stack([smooth(F_full[:, k], n_win) for k in range(3)]), \
        np.column_stack([smooth(M_full[:, k], n_win) for k in range(3)])
    cyl = cylinder_history(machine, t, at["lift_stroke"], at["tilt_stroke"], Fs, Ms)
    payload = np.interp(t, np.asarray(probe.time), np.asarray(probe.payload) * factor) if probe.time else \
        np.zeros(len(t))
    series = {
        "time_s": t, "travel_m": at["travel"], "lift_stroke_m": at["lift_stroke"],
        "tilt_stroke_m": at["tilt_stroke"], "insertion_depth_m": insertion, "bucket_angle_rad": angle,
        "fx_N": F_full[:, 0], "fy_N": F_full[:, 1], "fz_N": F_full[:, 2],
        "mx_Nm": M_full[:, 0], "my_Nm": M_full[:, 1], "mz_Nm": M_full[:, 2],
        "shovel_force_raw_N": -F_full[:, 0], "shovel_force_N": -Fs[:, 0], "vertical_force_N": Fs[:, 2],
        "hinge_torque_Nm": -Ms[:, 1], "side_plate_force_N": side, "payload_kg": payload,
        "lift_force_N": cyl["lift_force_N"], "tilt_force_N": cyl["tilt_force_N"],
        "lift_pressure_Pa": cyl["lift_pressure_Pa"], "tilt_pressure_Pa": cyl["tilt_pressure_Pa"],
    }
    fpk, ipk = peak(series["shovel_force_N"])
    _, ilift = peak(np.abs(series["lift_force_N"]))
    _, itilt = peak(np.abs(series["tilt_force_N"]))
    lag = min(abs(t[ilift] - t[ipk]), abs(t[itilt] - t[ipk]))
    final_payload = float(np.mean(probe.payload[-3:]) * factor) if probe.payload else 0.0
    heaped = bucket.capacity.heaped_m3
    trapped = int(max(probe.trapped)) if probe.trapped else 0
    if trapped:
        notes.append(f"up to {trapped} spheres were caught under the bucket floor (cutting edge "
                     f"{clearance:.3g} m above ground)")
    n_sph = int(sim.spheres.radii.shape[0])
    summary = ShovelSummary(
        machine=machine.name, mode="slice" if slice_mode else "full", scale=pile.spec.scale,
        slice_width_m=pile.spec.slice_width, bucket_width_m=B,
        peak_shovel_force_N=fpk, peak_time_s=float(t[ipk]), peak_insertion_depth_m=float(insertion[ipk]),
        peak_vertical_force_N=float(np.max(np.abs(series["vertical_force_N"]))),
        peak_hinge_torque_Nm=float(np.max(np.abs(series["hinge_torque_Nm"]))),
        max_insertion_depth_m=float(insertion.max()), payload_kg=final_payload,
        fill_factor=final_payload / (pile.bulk_density * heaped) if math.isfinite(pile.bulk_density) else math.nan,
        heaped_capacity_m3=heaped,
        peak_lift_force_N=float(np.max(np.abs(cyl["lift_force_N"]))),
        peak_tilt_force_N=float(np.max(np.abs(cyl["tilt_force_N"]))),
        peak_lift_pressure_Pa=float(np.max(np.abs(cyl["lift_pressure_Pa"]))),
        peak_tilt_pressure_Pa=float(np.max(np.abs(cyl["tilt_pressure_Pa"]))),
        peak_lift_time_s=float(t[ilift]), peak_tilt_time_s=float(t[itilt]), cylinder_peak_lag_s=float(lag),
        window_s=float(window), particles=len(sim.particles), spheres=n_sph, steps=int(steps), dt_s=dt,
        simulated_time_s=float(duration), wall_time_s=wall_run,
        particle_steps_per_s=n_sph * steps / max(wall_run, 1e-9), removed=int(sim.removed_count),
        trapped_max=trapped, pile_from_cache=pile.from_cache, pile_wall_time_s=pile.wall_time,
        notes=tuple(notes))
    end_angle = float(path.bucket_angle[-1])
    c, s = math.cos(end_angle), math.sin(end_angle)
    outline = np.vstack([bucket._section["inner"], bucket._section["outer"][::-1]])
    outline_world = np.column_stack([path.position[-1, 0] + c * outline[:, 0] - s * outline[:, 1],
                                     path.position[-1, 2] + s * outline[:, 0] + c * outline[:, 1]])
    return ShovelResult(summary=summary, series=series, pile=pile, path=path, trajectory=trajectory,
                        final_positions=sim.spheres.positions, final_radii=sim.spheres.radii,
                        bucket_outline=outline_world)


def _side_plates(machine: Any, pile: Pile, path: BucketPath, t: np.ndarray, objs: dict[str, Any]):
    """Side-plate load (T,2) [N] and planar moment (T,) [N m] at times ``t`` (slice mode)."""
    bucket = machine.bucket
    outline = np.vstack([bucket._section["inner"], bucket.strike_line(8)[::-1][1:-1]])
    spacing = max(0.02, 0.02 * machine.bucket_depth)
    pts, area = plate_points(outline, spacing)
    edge_line = bucket.strike_line(32)
    ds = float(np.linalg.norm(edge_line[1] - edge_line[0]))
    # samples of the pose at a coarse rate (the rule is smooth): every 20 ms
    tt = np.arange(0.0, path.time[-1] + 1e-9, 0.02)
    hx = np.interp(tt, path.time, path.position[:, 0])
    hz = np.interp(tt, path.time, path.position[:, 2])
    ang = np.interp(tt, path.time, path.bucket_angle)
    mu_w = float(pile.material.wall.static_friction)
    f, m = side_plate_load(pts, area, edge_line, ds, machine.config.bucket.plate_thickness, hx, hz, ang,
                           pile.surface_height, pile.bulk_density if math.isfinite(pile.bulk_density) else 0.0,
                           pile.face_angle_deg if math.isfinite(pile.face_angle_deg) else pile.target_face_angle_deg,
                           mu_w, 0.02)
    return (np.column_stack([np.interp(t, tt, f[:, 0]), np.interp(t, tt, f[:, 1])]), np.interp(t, tt, m))
