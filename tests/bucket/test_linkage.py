"""Z-bar linkage: loop closure, Jacobian vs finite differences, power balance, statics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wheelloader.bucket import CLASS_NAMES, load_class
from wheelloader.errors import InputError

M5 = load_class("5t")


def reachable(machine, u1: float, u2: float):
    """Pose at fractions (u1, u2) of the stroke ranges, or None if that pair does not close."""
    s1max, s2max = machine.linkage.stroke_limits
    try:
        return machine.linkage.solve(u1 * s1max, u2 * s2max)
    except InputError:
        return None


fractions = st.floats(0.02, 0.98)


@pytest.mark.parametrize("name", CLASS_NAMES)
def test_loop_closure_every_link_length(name):
    m = load_class(name)
    lk = m.linkage
    d = lk.design
    # rigid distances taken straight from the design's hard points (reference pose of the YAML)
    hp = {k: np.asarray(getattr(d, n), dtype=float) for k, n in (
        ("A", "boom_pivot"), ("D", "lift_cylinder_rod"), ("F", "rocker_pivot"), ("G", "bucket_hinge"),
        ("H", "tilt_cylinder_rod"), ("K", "rocker_link"), ("J", "bucket_link"))}
    ref = {a + b: math.dist(hp[a], hp[b]) for a, b in (
        ("A", "D"), ("A", "F"), ("A", "G"), ("D", "F"), ("F", "G"), ("D", "G"),
        ("F", "H"), ("F", "K"), ("H", "K"), ("K", "J"), ("G", "J"))}
    rng = np.random.default_rng(4)
    n_ok = 0
    for u1, u2 in rng.uniform(0, 1, size=(40, 2)):
        pose = reachable(m, u1, u2)
        if pose is None:
            continue
        n_ok += 1
        P = pose.points
        for key, length in ref.items():
            assert abs(math.dist(P[key[0]], P[key[1]]) - length) < 1e-9, key
        # frame pins stay put; the cylinders have their closed length plus the stroke
        for k, n in (("A", "boom_pivot"), ("C", "lift_cylinder_base"), ("E", "tilt_cylinder_base")):
            assert np.array_equal(P[k], np.asarray(getattr(d, n), dtype=float))
        assert math.dist(P["C"], P["D"]) == pytest.approx(d.lift_cylinder.closed_length + pose.lift_stroke,
                                                          abs=1e-9)
        assert math.dist(P["E"], P["H"]) == pytest.approx(d.tilt_cylinder.closed_length + pose.tilt_stroke,
                                                          abs=1e-9)
    assert n_ok >= 30


@settings(max_examples=40, deadline=None)
@given(u1=fractions, u2=fractions, bx=st.floats(-0.5, 1.5), bz=st.floats(-0.5, 1.0))
def test_jacobian_matches_central_differences(u1, u2, bx, bz):
    lk = M5.linkage
    pose = reachable(M5, u1, u2)
    if pose is None:
        return
    body = np.array([bx, bz])
    jac = lk.jacobian(pose.lift_stroke, pose.tilt_stroke, tuple(body))
    h = 1e-6
    for j in range(2):
        dp = np.zeros(2)
        dp[j] = h
        try:
            a = lk.solve(*(np.array([pose.lift_stroke, pose.tilt_stroke]) + dp))
            b = lk.solve(*(np.array([pose.lift_stroke, pose.tilt_stroke]) - dp))
        except InputError:
            return
        fd = np.concatenate([(a.bucket_point(body) - b.bucket_point(body)) / (2 * h),
                             [(a.bucket_angle - b.bucket_angle) / (2 * h)]])
        scale = np.linalg.norm(jac[:, j])
        assert np.linalg.norm(fd - jac[:, j]) <= 1e-6 * scale


@settings(max_examples=40, deadline=None)
@given(u1=fractions, u2=fractions, r1=st.floats(-0.2, 0.2), r2=st.floats(-0.2, 0.2),
       fx=st.floats(-3e5, 3e5), fz=st.floats(-3e5, 3e5), tau=st.floats(-2e5, 2e5), bx=st.floats(0.0, 1.5))
def test_power_balance_virtual_work(u1, u2, r1, r2, fx, fz, tau, bx):
    """f . s_dot = -(F . v_P + tau theta_dot) + dV/dt, rates and dV/dt by finite differences."""
    lk = M5.linkage
    pose = reachable(M5, u1, u2)
    if pose is None or abs(r1) + abs(r2) < 1e-3:
        return
    point = np.array([bx, -0.2])
    payload = 2000.0
    res = lk.cylinder_forces(pose.lift_stroke, pose.tilt_stroke, (fx, fz), tau, tuple(point),
                             payload_mass=payload, payload_point=tuple(M5.bucket.load_centroid))
    f = np.array([res["lift_force_N"], res["tilt_force_N"]])
    rates = np.array([r1, r2])
    # central differences over strokes of h * rate: h = 1e-5 keeps the round-off of the pose
    # (~1e-16 m per point, over displacements down to 1e-8 m) far below the 1e-6 tolerance
    h = 1e-5
    s = np.array([pose.lift_stroke, pose.tilt_stroke])
    try:
        a, b = lk.solve(*(s + h * rates)), lk.solve(*(s - h * rates))
    except InputError:
        return
    v_p = (a.bucket_point(point) - b.bucket_point(point)) / (2 * h)
    w = (a.bucket_angle - b.bucket_angle) / (2 * h)
    kw = {"payload_mass": payload, "payload_point": tuple(M5.bucket.load_centroid)}
    dv = (lk.potential_energy(a, **kw) - lk.potential_energy(b, **kw)) / (2 * h)
    load_power = -(fx * v_p[0] + fz * v_p[1] + tau * w)
    cyl_power = float(f @ rates)
    scale = abs(fx * v_p[0]) + abs(fz * v_p[1]) + abs(tau * w) + abs(dv) + abs(cyl_power)
    assert abs(cyl_power - (load_power + dv)) <= 1e-6 * scale


def test_tilt_force_by_free_body_diagram():
    """Without weights: bucket moment about the hinge is carried by the two-force link K-J;
    the rocker balances link and tilt cylinder about its pivot F (independent statics)."""
    lk = M5.linkage
    s1, s2 = 0.3 * lk.stroke_limits[0], 0.5 * lk.stroke_limits[1]
    pose = lk.solve(s1, s2)
    p = pose.points
    force, point = np.array([-8e4, 5e4]), np.array([1.2, -0.25])
    r_p = pose.bucket_point(point) - p["G"]
    moment_g = r_p[0] * force[1] - r_p[1] * force[0]
    u_kj = (p["J"] - p["K"]) / np.linalg.norm(p["J"] - p["K"])
    r_j = p["J"] - p["G"]
    # link tension t (pulling J towards K: force -t u_kj on the bucket) balances the load moment
    t = moment_g / (r_j[0] * u_kj[1] - r_j[1] * u_kj[0])
    # on the rocker: link pulls K towards J with t u_kj, cylinder pushes H along (H - E)
    r_k, r_h = p["K"] - p["F"], p["H"] - p["F"]
    u_eh = (p["H"] - p["E"]) / np.linalg.norm(p["H"] - p["E"])
    m_link = r_k[0] * (t * u_kj[1]) - r_k[1] * (t * u_kj[0])
    f_cyl = -m_link / (r_h[0] * u_eh[1] - r_h[1] * u_eh[0])
    vw = lk.cylinder_forces(s1, s2, tuple(force), 0.0, tuple(point), include_weight=False)
    assert vw["tilt_force_N"] == pytest.approx(f_cyl, rel=1e-9)


def test_inverse_kinematics_round_trip():
    lk = M5.linkage
    for u1, th in ((0.0, 0.0), (0.4, 0.3), (0.9, -0.5), (1.0, -0.7)):
        pose0 = lk.solve(u1 * lk.stroke_limits[0], lk.stroke_limits[1] / 2)
        s1, s2 = lk.inverse(float(pose0.hinge[1]), th)
        pose = lk.solve(s1, s2)
        assert pose.hinge[1] == pytest.approx(pose0.hinge[1], abs=1e-9)
        assert pose.bucket_angle == pytest.approx(th, abs=1e-9)


def test_pressures_from_forces_and_areas():
    lk = M5.linkage
    res = lk.cylinder_forces(0.1, 0.2, (0.0, -1e5), 0.0, (1.3, -0.3))
    cyl = lk.design.lift_cylinder
    area = cyl.count * math.pi * cyl.bore ** 2 / 4 if res["lift_force_N"] >= 0 else \
        cyl.count * math.pi * (cyl.bore ** 2 - cyl.rod ** 2) / 4
    assert res["lift_pressure_Pa"] == pytest.approx(abs(res["lift_force_N"]) / area, rel=1e-12)


def test_bad_strokes_and_unreachable_poses():
    lk = M5.linkage
    with pytest.raises(InputError, match="lift_stroke"):
        lk.solve(-0.1, 0.1)
    with pytest.raises(InputError, match="tilt_stroke"):
        lk.solve(0.1, lk.stroke_limits[1] + 0.01)
    with pytest.raises(InputError, match="hinge_height"):
        lk.inverse(50.0, 0.0)
    with pytest.raises(InputError, match="bucket_angle|cannot close"):
        lk.inverse(float(lk.solve(0, 0.1).hinge[1]), math.radians(170))
