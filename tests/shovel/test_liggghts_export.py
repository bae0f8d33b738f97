"""The LIGGGHTS 3.8 path of the bucket-in-pile case (``wheelloader.shovel.liggghts``).

(a) the table -> constant-velocity segments conversion, checked analytically (no LIGGGHTS);
(b) ``write_case`` round trip of the particles, the mesh and the script;
(c) slow: a plate pushed through a settled bed, then turned about its pin, in LIGGGHTS on
    2 ranks and in our engine, mean horizontal force within 15 %.
SI units throughout.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import re
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from wheelloader import dem
from wheelloader.dem.motion import quaternion_to_matrix

ROOT = Path(__file__).resolve().parents[2]


def _module():
    """``wheelloader.shovel.liggghts``, imported by name or, failing that, by path."""
    try:
        return importlib.import_module("wheelloader.shovel.liggghts")
    except ImportError:
        path = ROOT / "src" / "wheelloader" / "shovel" / "liggghts.py"
        spec = importlib.util.spec_from_file_location("wheelloader_shovel_liggghts", path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod
        spec.loader.exec_module(mod)
        return mod


L = _module()
EPS = np.finfo(float).eps


def _rot(axis, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * a])


def _plate(height: float = 0.13, width: float = 0.05):
    """A vertical plate in its body frame: x = 0, y in [0, width], z in [0, height] [m]."""
    v, f = dem.mesh.flat_grid_mesh((0.0, 0.0), (height, width), 0.0, 4, 2)
    return np.column_stack([np.zeros(len(v)), v[:, 1], v[:, 0]]), f


def _case(times, path, quats, ref=(0.0, 0.025, 0.13), dt=5e-5, **kw):
    v, f = _plate()
    base = dict(
        positions=[[0.3, 0.02, 0.01], [0.3, 0.04, 0.03]],
        radii=0.005,
        density=2500.0,
        particle_youngs_modulus=5e6,
        particle_poisson_ratio=0.3,
        wall_youngs_modulus=1.82e11,
        wall_poisson_ratio=0.3,
        restitution_pp=0.5,
        restitution_pw=0.5,
        friction_pp=0.5,
        friction_pw=0.3,
        rolling_friction_pp=0.1,
        rolling_friction_pw=0.1,
        box_lo=(-1.0, -1.0, -1.0),
        box_hi=(1.0, 1.0, 1.0),
        periodic=(False, False, False),
        ground_z=0.0,
        mesh_vertices=v,
        mesh_faces=f,
        motion_times=times,
        motion_positions=path,
        motion_quaternions=quats,
        reference_point=ref,
        dt=dt,
        sample_interval=10 * dt,
    )
    base.update(kw)
    return L.LiggghtsCase(**base)


def _random_table(rng, n: int, dt: float, on_grid: bool = True):
    """A wandering path: random steps of the origin and random-axis turns up to 0.4 rad."""
    steps = rng.integers(20, 200, size=n - 1)
    t = np.concatenate([[0.0], np.cumsum(steps) * dt])
    if not on_grid:
        t[1:] += rng.uniform(-0.45, 0.45, size=n - 1) * dt
    pos = np.cumsum(np.vstack([[0.1, 0.2, 0.3], rng.normal(0, 0.02, size=(n - 1, 3))]), axis=0)
    q = [np.array([1.0, 0, 0, 0])]
    for _ in range(n - 1):
        q.append(L._qmul(_rot(rng.normal(size=3), rng.uniform(0.0, 0.4)), q[-1]))
    return t, pos, np.array(q)


def _pose_points(case, pos, q) -> np.ndarray:
    return pos + case.mesh_vertices @ quaternion_to_matrix(q).T


def _apply(points: np.ndarray, seg, order: str) -> np.ndarray:
    """What LIGGGHTS 3.8 does to the mesh nodes over one segment, for the two orders of
    superposed ``move/mesh`` fixes (established against the binary: see the module docstring
    of wheelloader.shovel.liggghts). ``linear_first``: rotation about the origin carried along
    by the translation; ``rotate_first``: rotation about the fixed origin of the translated mesh."""
    r = quaternion_to_matrix(_rot(seg.axis, seg.angle)) if seg.rotates else np.eye(3)
    d = seg.velocity * seg.duration
    if order == "linear_first":
        return (points - seg.origin) @ r.T + seg.origin + d
    return (points + d - seg.origin) @ r.T + seg.origin


# ============================================================================ (a) motion
def test_segments_end_exactly_on_every_table_pose():
    """Composing the segments' rigid maps (pin-translation, turn about the moving pin) from the
    first pose reaches every knot pose. Derived tolerance: each segment is one rotation and
    one translation of points of size <= X (|coordinates|), i.e. a few roundings of
    relative size eps each, so after k segments the error is below 16 k eps X."""
    rng = np.random.default_rng(7)
    dt = 1e-4
    t, pos, q = _random_table(rng, 12, dt)
    case = _case(t, pos, q, dt=dt)
    segs = L.motion_segments(case)
    assert len(segs) == 11 and sum(s.steps for s in segs) == case.total_steps
    pts = _pose_points(case, pos[0], q[0])
    x_scale = np.abs(pos).max() + np.abs(case.mesh_vertices).max()
    for k, seg in enumerate(segs, start=1):
        pts = _apply(pts, seg, "linear_first")
        want = _pose_points(case, pos[k], q[k])
        assert np.abs(pts - want).max() <= 16 * k * EPS * x_scale
        # segment_pose (the path given to our engine) agrees at the knots
        x, qq = L.segment_pose(case, t[k])
        assert np.abs(_pose_points(case, x, qq) - want).max() <= 16 * k * EPS * x_scale
    # and at a mid-segment time it is the uniform turn about the uniformly moving pin
    seg = segs[3]
    half = type(seg)(
        seg.start_step,
        seg.steps,
        seg.duration / 2,
        seg.velocity,
        seg.origin,
        seg.axis,
        seg.angle / 2,
        seg.q_start,
    )
    mid = _apply(_pose_points(case, pos[3], q[3]), half, "linear_first")
    x, qq = L.segment_pose(case, t[3] + seg.duration / 2)
    assert np.abs(_pose_points(case, x, qq) - mid).max() <= 64 * EPS * x_scale


def test_other_fix_order_would_drift_within_the_derived_bound():
    """With ``rotate`` defined before ``linear`` the rotation origin would stay put while the
    mesh translates by d: each node ends off by (R - I) d, |.| = 2 sin(theta/2) |d_perp| <=
    2 sin(theta/2) |d|. Summed over the segments this bounds the drift; the bound is tight
    for one segment with d perpendicular to the axis."""
    rng = np.random.default_rng(3)
    dt = 1e-4
    t, pos, q = _random_table(rng, 8, dt)
    case = _case(t, pos, q, dt=dt)
    segs = L.motion_segments(case)
    good = bad = _pose_points(case, pos[0], q[0])
    bound = 0.0
    for seg in segs:
        good = _apply(good, seg, "linear_first")
        bad = _apply(bad, seg, "rotate_first")
        bound += 2 * math.sin(seg.angle / 2) * np.linalg.norm(seg.velocity * seg.duration)
    err = np.abs(bad - good).max()
    assert 1e-6 < err <= bound * (1 + 1e-9)
    # one segment, translation normal to the axis: the bound is attained by every node
    turn = [[1, 0, 0, 0], _rot((0, 1, 0), 0.3)]
    c1 = _case([0.0, 0.01], [[0, 0, 0], [0.03, 0, 0]], turn, ref=(0, 0, 0), dt=dt)
    (seg,) = L.motion_segments(c1)
    p0 = _pose_points(c1, np.zeros(3), np.array([1.0, 0, 0, 0]))
    drift = np.linalg.norm(_apply(p0, seg, "rotate_first") - _apply(p0, seg, "linear_first"), axis=1)
    np.testing.assert_allclose(drift, 2 * math.sin(0.15) * 0.03, rtol=1e-12)


def test_knots_off_the_step_grid_cost_at_most_half_a_step_of_motion():
    """Knot times are rounded to whole steps; LIGGGHTS then reaches the knot pose up to dt/2
    early or late, i.e. within (|v| + |omega| r_max) dt / 2 of the table at the table time,
    while every knot pose itself is still reached exactly."""
    rng = np.random.default_rng(11)
    dt = 1e-4
    t, pos, q = _random_table(rng, 10, dt, on_grid=False)
    case = _case(t, pos, q, dt=dt)
    segs = L.motion_segments(case)
    pts = _pose_points(case, pos[0], q[0])
    r_max = np.abs(case.mesh_vertices - case.reference_point).max() * math.sqrt(3)
    for k, seg in enumerate(segs, start=1):
        pts = _apply(pts, seg, "linear_first")
        np.testing.assert_allclose(pts, _pose_points(case, pos[k], q[k]), atol=1e-13)
        assert abs(case.motion_times[0] + (seg.start_step + seg.steps) * dt - t[k]) <= dt / 2 + 1e-15
        x, qq = L.segment_pose(case, t[k])
        near = segs[k - 1 : k + 1]  # the segments on either side of the knot
        speed = max(np.linalg.norm(s_.velocity) + np.linalg.norm(s_.omega) * r_max for s_ in near)
        err = np.abs(_pose_points(case, x, qq) - _pose_points(case, pos[k], q[k])).max()
        assert err <= speed * dt / 2 * (1 + 1e-9) + 1e-13


def test_knots_closer_than_a_step_are_merged_and_bad_input_is_refused():
    dt = 1e-3
    q0 = [1.0, 0, 0, 0]
    c = _case([0.0, 0.0002, 0.01], [[0, 0, 0], [0, 0, 0.001], [0.01, 0, 0]], [q0, q0, q0], dt=dt)
    (seg,) = L.motion_segments(c)
    assert seg.steps == 10 and not seg.rotates and math.isinf(seg.period)
    np.testing.assert_allclose(seg.velocity, [1.0, 0, 0])
    with pytest.raises(L.InputError):
        _case([0.0, 0.0001], [[0, 0, 0], [0, 0, 0]], [q0, q0], dt=dt)
    with pytest.raises(L.InputError):
        _case([0.0, 0.01], [[0, 0, 0], [0, 0, 0]], [q0, q0], dt=dt, restitution_pp=0.0)
    assert L.cdt_from_edem_standard(0.1) == pytest.approx(0.2)
    assert L.cdt_from_edem_standard(0.1, wall=True) == pytest.approx(0.1)


def test_run_case_names_the_install_command_when_liggghts_is_missing(tmp_path):
    q0 = [1.0, 0, 0, 0]
    c = _case([0.0, 0.01], [[0, 0, 0], [0.01, 0, 0]], [q0, q0])
    L.write_case(c, tmp_path)
    with pytest.raises(L.InputError, match="apt-get install -y liggghts openmpi-bin"):
        L.run_case(tmp_path, liggghts="no-such-liggghts-binary")


# ============================================================================ (b) files
def test_write_case_round_trips_particles_mesh_and_script(tmp_path):
    rng = np.random.default_rng(5)
    n = 300
    p = rng.uniform((0.0, 0.0, 0.01), (0.4, 0.05, 0.1), size=(n, 3))
    p[0, 1] = -0.01  # outside the periodic y range: wrapped on writing
    radii = rng.uniform(0.004, 0.006, size=n)
    t = [0.0, 0.05, 0.2]
    pos = [[0.05, 0, 0.015], [0.1, 0, 0.015], [0.12, 0, 0.03]]
    q = [[1.0, 0, 0, 0], [1.0, 0, 0, 0], _rot((0, 1, 0), -0.4)]
    case = _case(
        t,
        pos,
        q,
        positions=p,
        radii=radii,
        box_lo=(0, 0, -0.01),
        box_hi=(0.4, 0.05, 0.3),
        periodic=(True, True, False),
    )
    script = L.write_case(case, tmp_path)
    # particles
    lines = (tmp_path / "data.particles").read_text().splitlines()
    assert f"{n} atoms" in lines and "2 atom types" in lines
    atoms = np.loadtxt(lines[lines.index("Atoms") + 2 :])
    assert atoms.shape == (n, 7)
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, n + 1))
    np.testing.assert_array_equal(atoms[:, 1], 1)
    np.testing.assert_array_equal(atoms[:, 2], 2 * radii)  # repr floats: exact
    np.testing.assert_array_equal(atoms[:, 3], 2500.0)
    want = p.copy()
    want[0, 1] += 0.05
    np.testing.assert_allclose(atoms[:, 4:], want, rtol=0, atol=1e-16)
    np.testing.assert_array_equal(atoms[1:, 4:], p[1:])
    # mesh at its first pose
    v, f = dem.read_stl(tmp_path / "bucket.stl")
    got = np.sort(v[f].reshape(-1, 3), axis=0)
    ref = np.sort((case.mesh_vertices + np.array(pos[0]))[case.mesh_faces].reshape(-1, 3), axis=0)
    np.testing.assert_allclose(got, ref, atol=1e-15)
    # script: one run per segment, linear before rotate, unfixed in reverse order
    s = script.read_text()
    runs = [int(x) for x in re.findall(r"^run (\d+)$", s, flags=re.M)]
    assert runs == [s_.steps for s_ in L.motion_segments(case)] == [1000, 3000]
    assert "boundary        p p f" in s and "hard_particles  yes" in s
    assert "rolling_friction cdt primitive type 2 zplane 0.0" in s
    ref_pt = [float(x) for x in re.search(r"reference_point (\S+) (\S+) (\S+)", s).groups()]
    np.testing.assert_allclose(ref_pt, [0.05, 0.025, 0.145], rtol=1e-15)
    last = s.split("# segment 1")[1]
    assert (
        last.index("linear")
        < last.index("rotate")
        < last.index("run")
        < last.index("unfix mv_rot")
        < last.index("unfix mv_lin")
    )
    period = float(re.search(r"period (\S+)", last).group(1))
    assert period == pytest.approx(2 * math.pi * 0.15 / 0.4)
    axis = [float(x) for x in re.search(r"axis (\S+) (\S+) (\S+)", last).groups()]
    assert axis == [0.0, -1.0, 0.0]  # -0.4 rad about +y is +0.4 rad about -y
    assert "coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.3" in s


# ============================================================================ (c) engines
R = 0.005
GLASS = dem.Material("glass", density=2500.0, poisson_ratio=0.3, youngs_modulus=5e6)
PP = dem.Interaction(restitution=0.5, static_friction=0.5, rolling_friction=0.1, rolling_model="cdt")
PW = dem.Interaction(restitution=0.5, static_friction=0.3, rolling_friction=0.1, rolling_model="cdt")
BOX = dem.Box((0.0, 0.0, -0.01), (0.4, 0.05, 0.3), periodic=(True, True, False))
DT = 1e-4
PIN = np.array([0.0, 0.025, 0.13])  # body frame: top edge of the plate


def _sim(steel, sensor_every=1, dt=DT):
    sim = dem.Simulation(BOX, dt=dt, threads=2, sensor_every=sensor_every, overlap_tolerance=0.1)
    sim.set_interaction(GLASS, GLASS, PP)
    sim.set_interaction(GLASS, steel, PW)
    sim.add_plane((0, 0, 0), (0, 0, 1), steel, name="floor")
    return sim


def _shovel_table():
    """Hold 0.05 s, push 0.15 m in +x at 0.5 m/s, then curl: turn -0.6 rad about y (lower
    edge forward and up) about the pin in 0.1 s while moving on 0.02 m. Knots every 10 ms."""
    t = np.round(np.arange(0.0, 0.45 + 1e-9, 0.01), 10)
    pin_x = np.interp(t, [0.0, 0.05, 0.35, 0.45], [0.05, 0.05, 0.20, 0.22])
    ang = np.interp(t, [0.0, 0.35, 0.45], [0.0, 0.0, -0.6])
    q = np.array([_rot((0, 1, 0), a) for a in ang])
    pins = np.column_stack([pin_x, np.full_like(t, 0.025), np.full_like(t, 0.015 + PIN[2])])
    pos = np.array([p - quaternion_to_matrix(qq) @ PIN for p, qq in zip(pins, q, strict=True)])
    return t, pos, q


@pytest.mark.slow
@pytest.mark.timeout(600)
@pytest.mark.skipif(
    shutil.which("liggghts") is None or shutil.which("mpirun") is None,
    reason="LIGGGHTS 3.8 not installed (apt-get install -y liggghts openmpi-bin)",
)
def test_plate_through_bed_matches_liggghts(tmp_path):
    steel = dem.demo.steel()
    verts, faces = _plate()
    t, pos, q = _shovel_table()
    # 1. a bed of 2,000 spheres settled by our engine around the plate at its start pose
    sim = _sim(steel)
    start = pos[0] + verts @ quaternion_to_matrix(q[0]).T
    sim.add_mesh(start, faces, steel, name="plate")
    sim.fill(dem.BoxRegion((0.0, 0.0, 0.0), (0.4, 0.05, 0.28)), count=2000, radius=R, material=GLASS, seed=1)
    sim.settle(0.3, ke_threshold_per_particle=1e-8)
    bed = sim.spheres
    n = len(bed.radii)
    assert n == 2000
    case = L.LiggghtsCase(
        positions=bed.positions,
        radii=bed.radii,
        density=GLASS.density,
        particle_youngs_modulus=GLASS.youngs_modulus,
        particle_poisson_ratio=GLASS.poisson_ratio,
        wall_youngs_modulus=steel.youngs_modulus,
        wall_poisson_ratio=steel.poisson_ratio,
        restitution_pp=PP.restitution,
        restitution_pw=PW.restitution,
        friction_pp=PP.static_friction,
        friction_pw=PW.static_friction,
        rolling_friction_pp=PP.rolling_friction,
        rolling_friction_pw=PW.rolling_friction,
        box_lo=BOX.lo,
        box_hi=BOX.hi,
        periodic=BOX.periodic,
        ground_z=0.0,
        mesh_vertices=verts,
        mesh_faces=faces,
        motion_times=t,
        motion_positions=pos,
        motion_quaternions=q,
        reference_point=PIN,
        dt=DT,
        sample_interval=0.005,
        gravity=(0.0, 0.0, -dem.demo.GRAVITY),
    )
    # 2. LIGGGHTS on 2 ranks
    L.write_case(case, tmp_path)
    L.run_case(tmp_path, ranks=2, timeout=300)
    lig = L.read_force(tmp_path)
    assert lig["atoms"] == n
    # the mesh ends on the table's last pose (dump mesh/stl keeps 6 significant digits)
    v_end, f_end = dem.read_stl(tmp_path / f"mesh_{case.total_steps}.stl")
    want = pos[-1] + verts @ quaternion_to_matrix(q[-1]).T
    np.testing.assert_allclose(
        np.sort(v_end[f_end].reshape(-1, 3), axis=0), np.sort(want[faces].reshape(-1, 3), axis=0), atol=2e-6
    )
    # 3. our engine, same bed at rest, same path (segment_pose), same sampling
    ours = _sim(steel, sensor_every=case.sample_every)
    ours.add_spheres(bed.positions, bed.radii, GLASS)
    motion = dem.PrescribedMotion.from_callable(
        lambda tt: L.segment_pose(case, tt), velocity_func=lambda tt: L.segment_velocity(case, tt)
    )
    wall = ours.add_mesh(verts, faces, steel, name="plate", motion=motion, reference_point=PIN)
    ours.step(10)  # compile outside the timing
    wall.history.clear()
    t0 = time.perf_counter()
    ours.step(case.total_steps - 10)
    our_rate = n * (case.total_steps - 10) / (time.perf_counter() - t0)
    h_t, h_f, h_m = wall.history.time, wall.history.force, wall.history.torque
    # 4. compare over the push (after the first contact transient) and over the curl
    push = (0.10, 0.35)
    curl = (0.35, 0.45)

    def mean(tt, x, win):
        m = (tt > win[0] + 1e-9) & (tt <= win[1] + 1e-9)
        return x[m].mean(axis=0)

    fl, fo = mean(lig["time_s"], lig["force_N"], push), mean(h_t, h_f, push)
    ml, mo = mean(lig["time_s"], lig["torque_Nm"], push), mean(h_t, h_m, push)
    cl, co = mean(lig["time_s"], lig["torque_Nm"], curl), mean(h_t, h_m, curl)
    print(
        f"\nmean push force x [N]: LIGGGHTS {fl[0]:.3f}, ours {fo[0]:.3f} ({fo[0] / fl[0] - 1:+.1%}); "
        f"z: {fl[2]:.3f} vs {fo[2]:.3f}"
    )
    print(
        f"mean push torque y about pin [N m]: LIGGGHTS {ml[1]:.4f}, ours {mo[1]:.4f}; "
        f"curl: {cl[1]:.4f} vs {co[1]:.4f}"
    )
    print(
        f"particle-steps/s: LIGGGHTS (2 ranks) {lig['particle_steps_per_s']:.3g}, "
        f"ours (2 threads) {our_rate:.3g}"
    )
    assert fl[0] < -1.0  # the bed resists the push (force on the plate along -x)
    assert fo[0] == pytest.approx(fl[0], rel=0.15)
    # the torque about the pin follows from the same contacts: same sign and size
    assert mo[1] == pytest.approx(ml[1], rel=0.25)
