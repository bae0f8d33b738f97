"""MeshWall, mesh builders and transforms: validation, frames, sensor history, checkpoints."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from wheelloader.dem.mesh import MeshWall, box_mesh, flat_grid_mesh, transform_points, triangle_normals
from wheelloader.dem.motion import PrescribedMotion
from wheelloader.dem.stl import write_stl
from wheelloader.errors import InputError

STEEL = object()  # MeshWall stores the material without inspecting it


def _square():
    return flat_grid_mesh((-0.5, -0.5), (0.5, 0.5), 0.0, 2, 2)


def test_box_mesh_is_closed_with_inward_normals() -> None:
    lo, hi = np.array([0.0, -1.0, 2.0]), np.array([1.0, 0.5, 2.7])
    v, f = box_mesh(lo, hi)
    assert v.shape == (8, 3) and f.shape == (12, 3)
    tris = v[f]
    normals = triangle_normals(tris)
    centroid = tris.mean(axis=1)
    assert np.all(np.sum(normals * ((lo + hi) / 2 - centroid), axis=1) > 0)
    # total area = box surface; each directed edge appears once and its reverse once (closed, consistent)
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1).sum()
    d = hi - lo
    assert area == pytest.approx(2 * (d[0] * d[1] + d[1] * d[2] + d[0] * d[2]), rel=1e-14)
    edges = {(int(a), int(b)) for tri in f for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0]))}
    assert len(edges) == 36 and all((b, a) in edges for a, b in edges)
    # signed volume (divergence theorem) is minus the box volume for inward normals
    vol = np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])).sum() / 6
    assert vol == pytest.approx(-np.prod(d), rel=1e-12)
    v2, f2 = box_mesh(lo, hi, inward=False)
    vol2 = np.einsum("ij,ij->i", v2[f2][:, 0], np.cross(v2[f2][:, 1], v2[f2][:, 2])).sum() / 6
    assert vol2 == pytest.approx(np.prod(d), rel=1e-12)


def test_flat_grid_mesh_counts_area_and_normals() -> None:
    v, f = flat_grid_mesh((0.0, 1.0), (2.0, 1.5), 0.3, 5, 3)
    assert f.shape == (30, 3) and v.shape == (24, 3)
    tris = v[f]
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    assert area.sum() == pytest.approx(1.0, rel=1e-14)
    np.testing.assert_allclose(area, 1.0 / 30, rtol=1e-12)
    np.testing.assert_allclose(triangle_normals(tris), np.tile([0, 0, 1.0], (30, 1)), atol=1e-15)
    np.testing.assert_allclose(v[:, 2], 0.3)


def test_transform_points_matches_scipy() -> None:
    r = Rotation.random(random_state=3)
    pts = np.random.default_rng(1).normal(size=(5, 3))
    x = np.array([1.0, -2.0, 0.5])
    np.testing.assert_allclose(
        transform_points(pts, x, r.as_quat(scalar_first=True)), r.apply(pts) + x, atol=1e-14
    )


def test_fixed_wall_geometry_and_sensor() -> None:
    v, f = _square()
    w = MeshWall(v, f, STEEL, name="floor", reference_point=(0.1, 0.2, 0.3))
    assert w.n_triangles == 8 and not w.is_moving
    tris = w.triangles_world(1.0)
    assert tris.shape == (8, 3, 3) and tris.dtype == np.float64 and tris.flags.c_contiguous
    np.testing.assert_array_equal(tris, v[f])
    np.testing.assert_array_equal(w.reference_point_world(5.0), [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(w.force, 0.0)
    w.record(0.0, [0, 0, -1.0], [0, 0.1, 0])
    w.record(0.5, [0, 0, -2.0], [0, 0.2, 0])
    w.record([1.0, 1.5], [[0, 0, -3.0], [0, 0, -4.0]], np.zeros((2, 3)))  # bulk samples
    assert len(w.history) == 4
    with pytest.raises(InputError):
        w.record([2.0, 2.5], [[0, 0, 1.0]], np.zeros((2, 3)))
    np.testing.assert_array_equal(w.history.time, [0.0, 0.5, 1.0, 1.5])
    np.testing.assert_array_equal(w.history.force[:, 2], [-1.0, -2.0, -3.0, -4.0])
    np.testing.assert_array_equal(w.history.torque[:, 1], [0.1, 0.2, 0.0, 0.0])


def test_rotating_wall_kinematics_are_rigid_body() -> None:
    # rotation about z at 2 rad/s about the world point (1, 0, 0), body origin on the axis
    omega = 2.0
    times = np.linspace(0.0, 2.0, 21)
    quats = np.column_stack([np.cos(omega * times / 2), np.zeros((21, 2)), np.sin(omega * times / 2)])
    motion = PrescribedMotion(times, np.tile([1.0, 0.0, 0.0], (21, 1)), quats)
    v, f = _square()
    w = MeshWall(v, f, STEEL, name="paddle", motion=motion, reference_point=(0.5, 0.0, 0.0))
    t = 0.6
    ang = omega * t
    rot = np.array([[math.cos(ang), -math.sin(ang), 0], [math.sin(ang), math.cos(ang), 0], [0, 0, 1]])
    np.testing.assert_allclose(w.triangles_world(t), (v @ rot.T + [1, 0, 0])[f], atol=1e-9)
    np.testing.assert_allclose(
        w.reference_point_world(t), [1 + 0.5 * math.cos(ang), 0.5 * math.sin(ang), 0], atol=1e-9
    )
    # material velocity at a world point y: omega x (y - axis point), speed = omega * distance
    y = np.array([[1.0, 0.3, 0.0], [1.4, 0.0, 0.2]])
    np.testing.assert_allclose(w.point_velocities(y, t), [[-0.6, 0.0, 0.0], [0.0, 0.8, 0.0]], atol=1e-9)
    lo, hi = w.bounds(t)
    assert np.all(lo <= w.triangles_world(t).reshape(-1, 3).min(axis=0) + 1e-15)


def test_callable_motion_is_wrapped() -> None:
    v, f = _square()
    w = MeshWall(v, f, STEEL, name="plate", motion=lambda t: ((0.1 * t, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)))
    assert w.is_moving and not w.motion.is_tabulated
    np.testing.assert_allclose(w.velocity(3.0)[0], [0.1, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(w.triangles_world(2.0), v[f] + [0.2, 0, 0], atol=1e-15)


def test_state_dict_round_trip_with_tabulated_motion() -> None:
    times = np.array([0.0, 1.0, 2.0])
    motion = PrescribedMotion(
        times, [[0, 0, 0], [0.5, 0, 0.1], [1, 0, 0]], Rotation.random(3, random_state=2).as_quat()
    )
    v, f = _square()
    w = MeshWall(v, f, STEEL, name="bucket", motion=motion, reference_point=(0, 0, 0.2))
    w.force[:] = [1, 2, 3]
    for i in range(100):
        w.record(i * 0.01, [i, 0, 0], [0, 0, -i])
    d = w.state_dict()
    assert d["motion_kind"] == "tabulated"
    w2 = MeshWall.from_state_dict(d, material=STEEL)
    assert w2.name == "bucket" and len(w2.history) == 100
    np.testing.assert_array_equal(w2.history.torque, w.history.torque)
    np.testing.assert_array_equal(w2.force, [1, 2, 3])
    for t in (0.3, 1.7, 5.0):
        np.testing.assert_array_equal(w2.triangles_world(t), w.triangles_world(t))
        np.testing.assert_array_equal(w2.reference_point_world(t), w.reference_point_world(t))


def test_state_dict_with_callable_warns_on_load() -> None:
    v, f = _square()
    w = MeshWall(v, f, STEEL, name="plate", motion=lambda t: ((t, 0, 0), (1, 0, 0, 0)))
    d = w.state_dict()
    assert d["motion_kind"] == "callable"
    with pytest.warns(UserWarning, match="re-attach"):
        w2 = MeshWall.from_state_dict(d)
    assert w2.motion_missing and not w2.is_moving
    assert w2.state_dict()["motion_kind"] == "callable"  # still flagged when saved again
    w2.motion = lambda t: ((t, 0, 0), (1, 0, 0, 0))
    assert not w2.motion_missing
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        MeshWall.from_state_dict(d, motion=w2.motion)


def test_from_stl(tmp_path: Path) -> None:
    v, f = box_mesh((0, 0, 0), (0.5, 0.25, 0.125))
    path = write_stl(tmp_path / "bin.stl", v * 1000.0, f)  # file in millimetres
    w = MeshWall.from_stl(path, STEEL, scale=1e-3)
    assert w.name == "bin" and w.n_triangles == 12
    np.testing.assert_allclose(w.triangles_world(0.0), v[f], rtol=1e-7)


@pytest.mark.parametrize(
    ("vertices", "faces", "field"),
    [
        ([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]], [[0, 1, 2]], "wall.vertices[2]"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]], "wall.faces[0]"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 0, 2]], "wall.faces[1]"),  # repeated vertex
        ([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]], "wall.faces[0]"),  # collinear
        ([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]], "wall.vertices"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0.5, 1, 2]], "wall.faces"),
    ],
)
def test_bad_meshes_are_rejected(vertices, faces, field) -> None:
    with pytest.raises(InputError) as info:
        MeshWall(vertices, faces, STEEL, name="wall")
    assert info.value.field == field


def test_bad_wall_arguments_are_rejected() -> None:
    v, f = _square()
    with pytest.raises(InputError, match="reference_point"):
        MeshWall(v, f, STEEL, name="w", reference_point=(0, 0))
    with pytest.raises(InputError, match="motion"):
        MeshWall(v, f, STEEL, name="w", motion=3.0)
    with pytest.raises(InputError, match="hi"):
        box_mesh((0, 0, 0), (1, 0, 1))
    with pytest.raises(InputError, match="nx"):
        flat_grid_mesh((0, 0), (1, 1), 0.0, 0, 2)


def test_transform_triangles_kernel_matches_numpy() -> None:
    from wheelloader.dem.mesh import transform_triangles

    v, f = box_mesh((0, 0, 0), (1, 2, 3))
    r = Rotation.random(random_state=7)
    x = np.array([0.5, -0.25, 2.0])
    out = np.empty((12, 3, 3))
    transform_triangles(v, f, x, r.as_quat(scalar_first=True), out)
    np.testing.assert_allclose(out, (r.apply(v) + x)[f], atol=1e-14)


def test_planes_and_meshes_share_one_wall_interface_and_history() -> None:
    from wheelloader.dem.simulation import ForceHistory, Plane
    from wheelloader.dem.walls import MeshHistory, Wall, WallHistory

    assert ForceHistory is WallHistory and MeshHistory is WallHistory
    plane = Plane((0, 0, 1.0), (0, 0, 2.0), STEEL, "floor")
    v, f = _square()
    mesh = MeshWall(v, f, STEEL, name="plate", reference_point=(0.1, 0.0, 0.0))
    for wall in (plane, mesh):
        assert isinstance(wall, Wall)
        assert wall.force.shape == (3,) and wall.torque.shape == (3,)
        assert isinstance(wall.history, WallHistory)
    # the plane's reference point defaults to its point; its normal is made unit length
    np.testing.assert_array_equal(plane.reference_point_world(0.3), [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(plane.normal, [0.0, 0.0, 1.0])
    # blocks and single samples land in one series, in order, bit for bit
    h = plane.history
    t = np.arange(100) * 1e-3
    force = np.column_stack([t, -t, 2 * t])
    h.record(t[:70], force[:70], -force[:70])
    for k in range(70, 100):
        h.append(t[k], force[k], -force[k])
    assert len(h) == 100
    np.testing.assert_array_equal(h.time, t)
    np.testing.assert_array_equal(h.force, force)
    np.testing.assert_array_equal(h.torque, -force)
    with pytest.raises(InputError):
        h.record(t[:3], force[:2], force[:3])


def test_to_dict_is_the_state_dict_of_before() -> None:
    v, f = _square()
    w = MeshWall(v, f, STEEL, name="plate")
    assert MeshWall.state_dict is MeshWall.to_dict and MeshWall.from_state_dict == MeshWall.from_dict
    w.record(0.5, (1.0, 2.0, 3.0), (0.0, 0.0, -1.0))
    w2 = MeshWall.from_dict(w.to_dict(), material=STEEL)
    np.testing.assert_array_equal(w2.history.force, [[1.0, 2.0, 3.0]])
    assert w2.to_dict()["motion_kind"] == "none"
