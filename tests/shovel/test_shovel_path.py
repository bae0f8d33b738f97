"""The bucket's path: the standard pass against its definition, the world placement against
the linkage's own kinematics, and bad trajectories refused before any DEM step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelloader.bucket import load_class
from wheelloader.errors import InputError
from wheelloader.shovel import PassSpec, bucket_path, read_trajectory, standard_pass
from wheelloader.shovel.path import payload_polygon, slice_mesh


@pytest.fixture(scope="module")
def machine():
    return load_class("5t")


def test_standard_pass_travels_gap_plus_k_L1_and_crowds_to_full_tilt(machine):
    spec = PassSpec(speed=0.6, gap=0.05)
    traj = standard_pass(machine, spec)
    depth = 1.013 * machine.bucket_depth  # the paper's L = k L1 (PAPER Eq. 2, k = 1.013)
    # exact distance of the ramped speed profile (trapezoidal integration of a piecewise-linear
    # speed is exact up to the sampling of the ramp corners)
    assert traj.travel[-1] == pytest.approx(spec.gap + depth, abs=2e-3)
    assert traj.tilt_stroke[-1] == pytest.approx(machine.linkage.stroke_limits[1], abs=1e-4)
    assert traj.tilt_stroke[0] == pytest.approx(machine.dig_strokes[1], abs=1e-12)
    # drive-in at the set speed: the largest speed equals it
    speed = np.diff(traj.travel) / np.diff(traj.time)
    assert speed.max() == pytest.approx(0.6, rel=1e-3)
    # rated tilt speed: full stroke in the rack-back time
    tilt_rate = np.diff(traj.tilt_stroke) / np.diff(traj.time)
    assert tilt_rate.max() == pytest.approx(machine.linkage.stroke_limits[1] / spec.rack_back_time, rel=1e-3)


def test_world_placement_matches_the_linkage(machine):
    traj = standard_pass(machine)
    path = bucket_path(machine, traj, toe_x=0.0, gap=0.05, edge_height=0.004)
    # at the start the cutting edge stands `gap` in front of the toe
    assert path.tip[0, 0] == pytest.approx(-0.05, abs=1e-9)
    # the cutting edge at its height above ground in the first pose
    assert path.tip[0, 1] == pytest.approx(0.004, abs=1e-12)
    # every tip position equals the linkage's own bucket_point plus the placement
    for i in (0, len(traj.time) // 2, len(traj.time) - 1):
        pose = machine.linkage.solve(traj.lift_stroke[i], traj.tilt_stroke[i])
        p = pose.bucket_point(machine.bucket.cutting_edge)
        assert path.tip[i, 0] == pytest.approx(path.start_x + traj.travel[i] + p[0], abs=1e-9)
        assert path.tip[i, 1] == pytest.approx(p[1] + path.z_shift, abs=1e-9)
    # the insertion at the end of the drive-in (where the crowd starts) is L = k L1
    crowd = int(np.argmax(traj.tilt_stroke > traj.tilt_stroke[0] + 1e-9))
    assert path.insertion[crowd] == pytest.approx(1.013 * machine.bucket_depth, abs=0.005)
    # the quaternion rotates the body tip onto the world tip
    from wheelloader.dem.motion import quaternion_to_matrix

    i = len(traj.time) - 1
    R = quaternion_to_matrix(path.quaternion[i])
    tip_body = np.array([machine.bucket.cutting_edge[0], 0.0, machine.bucket.cutting_edge[1]])
    world = path.position[i] + R @ tip_body
    assert world[0] == pytest.approx(path.tip[i, 0], abs=1e-9)
    assert world[2] == pytest.approx(path.tip[i, 1], abs=1e-9)


def test_slice_mesh_has_the_section_area_times_width(machine):
    """The extruded inner and outer sheets: total area = 2 x section length x width + rims."""
    b = machine.bucket
    verts, faces = slice_mesh(b, -0.2, 0.2)
    tri = verts[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
    sec = b._section
    length = sum(np.linalg.norm(np.diff(sec[k], axis=0), axis=1).sum() for k in ("inner", "outer"))
    rims = np.linalg.norm(sec["inner"][0] - sec["outer"][0]) + np.linalg.norm(
        sec["inner"][-1] - sec["outer"][-1]
    )
    assert area == pytest.approx((length + rims) * 0.4, rel=1e-9)


def test_payload_region_area_is_the_iso_heaped_section(machine):
    """Area of the payload outline x width = ISO 7546 heaped capacity (struck + 2:1 heap) plus
    the heap's two end slopes b^3/24, which a section (a prism across the width) does not have."""
    b = machine.bucket
    poly = payload_polygon(b)
    x, z = poly[:, 0], poly[:, 1]
    area = 0.5 * abs(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))
    cap = b.capacity
    b_strike = cap.strike_length_m
    assert area * machine.bucket_width - b_strike**3 / 24 == pytest.approx(cap.heaped_m3, rel=1e-3)


def _write(tmp_path, text):
    p = tmp_path / "t.csv"
    p.write_text(text, encoding="utf-8")
    return p


def test_trajectory_with_time_not_increasing_is_refused(tmp_path, machine):
    p = _write(
        tmp_path, "time_s,travel_m,lift_stroke_m,tilt_stroke_m\n0,0,0,0.2\n0.5,0.1,0,0.2\n0.4,0.2,0,0.2\n"
    )
    with pytest.raises(InputError, match="time_s"):
        read_trajectory(p, machine)


def test_trajectory_stroke_outside_the_cylinder_names_row_value_range(tmp_path, machine):
    smax = machine.linkage.stroke_limits[1]
    p = _write(tmp_path, f"time_s,travel_m,lift_stroke_m,tilt_stroke_m\n0,0,0,0.2\n0.5,0.1,0,{smax + 0.3}\n")
    with pytest.raises(InputError) as exc:
        read_trajectory(p, machine)
    msg = str(exc.value)
    assert "row 2" in msg and f"{smax + 0.3:g}"[:4] in msg and f"{smax:.4g}" in msg


def test_pass_speed_out_of_range_is_refused():
    with pytest.raises(InputError, match="speed"):
        PassSpec(speed=5.0)
    with pytest.raises(InputError, match="speed"):
        PassSpec(speed=math.nan)
