"""Stroke-driven bucket motion for the DEM and wrench -> cylinder-force histories."""

from __future__ import annotations

import numpy as np
import pytest

from wheelloader.bucket import bucket_motion, bucket_quaternion, cylinder_history, load_class
from wheelloader.bucket.trajectory import read_strokes, read_wrenches, write_motion
from wheelloader.errors import InputError

M5 = load_class("5t")


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vector v by unit quaternion q = (w, x, y, z): v' = q v q* (Hamilton product)."""
    w, u = q[0], q[1:]
    return v + 2 * w * np.cross(u, v) + 2 * np.cross(u, np.cross(u, v))


def strokes(n=21):
    s1max, s2max = M5.linkage.stroke_limits
    t = np.linspace(0, 4, n)
    lift = np.linspace(0, 0.5 * s1max, n)
    tilt = np.linspace(M5.dig_strokes[1], 0.9 * s2max, n)
    return t, lift, tilt


def test_motion_reproduces_the_cutting_edge_path():
    t, lift, tilt = strokes()
    travel = 0.8 * t
    mo = bucket_motion(M5, t, lift, tilt, travel, start_x=-2.0)
    assert np.allclose(np.linalg.norm(mo["quaternion"], axis=1), 1.0, atol=1e-14)
    tip_body = np.array([M5.bucket.cutting_edge[0], 0.0, M5.bucket.cutting_edge[1]])
    for i in range(len(t)):
        pose = M5.linkage.solve(lift[i], tilt[i])
        tip = pose.bucket_point(M5.bucket.cutting_edge)
        world = mo["position"][i] + rotate(mo["quaternion"][i], tip_body)
        assert world == pytest.approx([tip[0] + travel[i] - 2.0, 0.0, tip[1]], abs=1e-12)
        # the width axis stays the world y axis
        assert rotate(mo["quaternion"][i], np.array([0.0, 1.0, 0.0])) == pytest.approx([0, 1, 0], abs=1e-14)


def test_quaternion_sign_convention_tilt_back_raises_the_tip():
    q = bucket_quaternion(np.radians(30.0))
    tip = rotate(q, np.array([1.0, 0.0, 0.0]))
    assert tip == pytest.approx([np.cos(np.radians(30)), 0.0, np.sin(np.radians(30))], abs=1e-15)


def test_speed_is_integrated_exactly_for_linear_speed(tmp_path):
    t, lift, tilt = strokes(11)
    speed = 0.5 + 0.25 * t  # trapezoidal rule is exact for a linear speed
    path = tmp_path / "s.csv"
    lines = ["time_s,lift_stroke_m,tilt_stroke_m,speed_mps"]
    lines += [f"{a},{b},{c},{d}" for a, b, c, d in zip(t, lift, tilt, speed, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    data = read_strokes(path)
    assert data["travel"] == pytest.approx(0.5 * t + 0.125 * t ** 2, abs=1e-12)
    out = write_motion(tmp_path / "m.csv", bucket_motion(M5, data["time"], data["lift"], data["tilt"],
                                                        data["travel"]))
    header = out.read_text().splitlines()[0]
    assert header == "time_s,x_m,y_m,z_m,qw,qx,qy,qz"


def test_bad_stroke_row_is_named(tmp_path):
    s1max = M5.linkage.stroke_limits[0]
    path = tmp_path / "bad.csv"
    path.write_text(f"time_s,lift_stroke_m,tilt_stroke_m,travel_m\n0,0,0.3,0\n1,{s1max + 0.5},0.3,0.1\n")
    data = read_strokes(path)
    with pytest.raises(InputError, match="row 2.*lift_stroke"):
        bucket_motion(M5, data["time"], data["lift"], data["tilt"], data["travel"], source=str(path))
    path.write_text("time_s,lift_stroke_m,tilt_stroke_m,travel_m\n0,0,0.3,0\n0,0.1,0.3,0.1\n")
    with pytest.raises(InputError, match="row 2.*increasing"):
        read_strokes(path)


def test_cylinder_history_moment_about_the_hinge_matches_the_force_at_the_tip(tmp_path):
    """A world force F at the cutting edge equals F at the hinge plus the moment M = r x F
    (3-D cross product, world axes): the wrench input must give the same cylinder forces as
    the force applied at the tip itself."""
    t, lift, tilt = strokes(5)
    f_xz = np.array([-5e4, 2e4])
    tip = M5.bucket.cutting_edge
    force = np.tile([f_xz[0], 0.0, f_xz[1]], (5, 1))
    torque = np.empty((5, 3))
    for i in range(5):
        pose = M5.linkage.solve(lift[i], tilt[i])
        r = pose.bucket_point(tip) - pose.hinge
        torque[i] = np.cross([r[0], 0.0, r[1]], force[i])
    hist = cylinder_history(M5, t, lift, tilt, force, torque)
    for i in range(5):
        ref = M5.linkage.cylinder_forces(lift[i], tilt[i], tuple(f_xz), 0.0, tuple(tip))
        assert hist["lift_force_N"][i] == pytest.approx(ref["lift_force_N"], rel=1e-9)
        assert hist["tilt_force_N"][i] == pytest.approx(ref["tilt_force_N"], rel=1e-9)
        assert hist["lift_pressure_Pa"][i] == pytest.approx(ref["lift_pressure_Pa"], rel=1e-9)
    path = tmp_path / "w.csv"
    path.write_text("time_s,lift_stroke_m,tilt_stroke_m,fx_N,fz_N,my_Nm\n0,0.1,0.3,1,2,x\n")
    with pytest.raises(InputError, match="row 1.*my_Nm"):
        read_wrenches(path)


def test_motion_replays_in_the_dem_prescribed_motion():
    """Interface check with the DEM engine: its PrescribedMotion takes our arrays unchanged."""
    motion_mod = pytest.importorskip("wheelloader.dem.motion")
    t, lift, tilt = strokes(9)
    mo = bucket_motion(M5, t, lift, tilt, 0.5 * t)
    pm = motion_mod.PrescribedMotion(mo["time"], mo["position"], mo["quaternion"])
    tip_body = np.array([M5.bucket.cutting_edge[0], 0.0, M5.bucket.cutting_edge[1]])
    for i in (0, 4, 8):
        x, q = pm.pose(float(t[i]))
        tip = M5.linkage.solve(lift[i], tilt[i]).bucket_point(M5.bucket.cutting_edge)
        world = x + rotate(np.asarray(q), tip_body)
        assert world == pytest.approx([tip[0] + 0.5 * t[i], 0.0, tip[1]], abs=1e-9)


def test_missing_travel_and_speed_is_rejected_with_row(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("time_s,lift_stroke_m,tilt_stroke_m,travel_m\n0,0,0.3,0\n1,0,0.3,\n")
    with pytest.raises(InputError, match="row 2.*travel_m/speed_mps"):
        read_strokes(path)


def test_travel_and_speed_together_are_refused(tmp_path):
    # both columns given: which one drives the bucket would be a guess, so neither is taken
    path = tmp_path / "s.csv"
    path.write_text("time_s,lift_stroke_m,tilt_stroke_m,travel_m,speed_mps\n0,0,0.3,0,1\n1,0,0.3,1,1\n")
    with pytest.raises(InputError, match="give travel_m or speed_mps, not both"):
        read_strokes(path)
