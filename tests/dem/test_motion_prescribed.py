"""PrescribedMotion: interpolation, analytic velocities, bad input, checkpoint arrays."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from wheelloader.dem.motion import PrescribedMotion, quaternion_to_matrix
from wheelloader.errors import InputError


def _axis_angle_quat(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    angle = np.atleast_1d(angle)
    return np.column_stack([np.cos(angle / 2), np.outer(np.sin(angle / 2), axis)])


def _same_rotation(q1: np.ndarray, q2: np.ndarray, tol: float) -> bool:
    # q and -q are the same rotation
    d = np.abs(np.einsum("ij,ij->i", np.atleast_2d(q1), np.atleast_2d(q2)))
    return bool(np.all(np.abs(1.0 - d) < tol))


def test_table_reproduced_at_knots() -> None:
    rng = np.random.default_rng(3)
    times = np.cumsum(rng.uniform(0.1, 0.5, 7))
    positions = rng.normal(size=(7, 3))
    quats = Rotation.random(7, random_state=4).as_quat(scalar_first=True) * 2.5  # not normalised
    m = PrescribedMotion(times, positions, quats)
    pos, q = m.poses(times)
    np.testing.assert_allclose(pos, positions, atol=1e-12)
    np.testing.assert_allclose(q, quats / np.linalg.norm(quats, axis=1, keepdims=True), atol=1e-9)
    assert m.is_tabulated


def test_linear_path_gives_analytic_velocity_and_hold_outside() -> None:
    v0 = np.array([0.8, -0.2, 0.05])
    x0 = np.array([1.0, 2.0, 3.0])
    times = np.array([0.0, 0.4, 1.1, 2.0, 2.5])
    m = PrescribedMotion(times, x0 + np.outer(times, v0), np.tile([1.0, 0, 0, 0], (5, 1)))
    tq = np.linspace(0.0, 2.5, 41)
    pos, _ = m.poses(tq)
    v, w = m.velocities(tq)
    np.testing.assert_allclose(pos, x0 + np.outer(tq, v0), atol=1e-9)
    np.testing.assert_allclose(v, np.tile(v0, (41, 1)), atol=1e-9)
    np.testing.assert_allclose(w, 0.0, atol=1e-12)
    # held constant outside the table, with zero velocity
    p_before, _ = m.pose(-1.0)
    p_after, _ = m.pose(10.0)
    np.testing.assert_allclose(p_before, x0, atol=1e-12)
    np.testing.assert_allclose(p_after, x0 + 2.5 * v0, atol=1e-12)
    np.testing.assert_array_equal(m.velocity(10.0)[0], 0.0)


def test_constant_rate_rotation_gives_analytic_angular_velocity() -> None:
    axis = np.array([1.0, 2.0, -0.5])
    rate = 1.7  # rad/s
    times = np.linspace(0.0, 3.0, 13)  # total 5.1 rad: more than half a turn
    quats = _axis_angle_quat(axis, rate * times)
    quats[1::2] *= -1.0  # arbitrary sign flips in the table must not matter
    m = PrescribedMotion(times, np.zeros((13, 3)), quats)
    tq = np.linspace(0.0, 3.0, 37)
    _, q = m.poses(tq)
    v, w = m.velocities(tq)
    assert _same_rotation(q, _axis_angle_quat(axis, rate * tq), 1e-9)
    expected = rate * axis / np.linalg.norm(axis)
    np.testing.assert_allclose(w, np.tile(expected, (37, 1)), atol=1e-9)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)


def test_body_point_velocity_matches_finite_difference_of_a_generic_table() -> None:
    # independent check of frames: d/dt (x + R b) == v + omega x (R b)
    rng = np.random.default_rng(8)
    times = np.linspace(0.0, 2.0, 9)
    m = PrescribedMotion(times, rng.normal(size=(9, 3)), Rotation.random(9, random_state=9).as_quat())
    b = np.array([0.3, -0.7, 0.2])
    t, h = 0.77, 1e-6

    def world(tt: float) -> np.ndarray:
        x, q = m.pose(tt)
        return x + quaternion_to_matrix(q) @ b

    fd = (world(t + h) - world(t - h)) / (2 * h)
    x, q = m.pose(t)
    v, w = m.velocity(t)
    np.testing.assert_allclose(v + np.cross(w, quaternion_to_matrix(q) @ b), fd, rtol=1e-6, atol=1e-7)


def test_callable_motion_central_differences() -> None:
    axis = np.array([0.0, 0.0, 1.0])
    rate, v0 = 2.0, np.array([0.5, 0.0, -0.1])

    def func(t: float):
        return v0 * t, _axis_angle_quat(axis, rate * t)[0]

    m = PrescribedMotion.from_callable(func)
    assert not m.is_tabulated and m.to_arrays() is None
    v, w = m.velocity(1.3)
    np.testing.assert_allclose(v, v0, atol=1e-9)
    np.testing.assert_allclose(w, rate * axis, atol=1e-9)
    pos, q = m.poses([0.0, 1.0])
    np.testing.assert_allclose(pos[1], v0, atol=1e-15)


def test_single_sample_is_a_fixed_pose() -> None:
    m = PrescribedMotion([0.0], [[1.0, 2.0, 3.0]], [[0.0, 0.0, 0.0, 2.0]])
    x, q = m.pose(5.0)
    np.testing.assert_allclose(x, [1, 2, 3])
    np.testing.assert_allclose(q, [0, 0, 0, 1])
    np.testing.assert_array_equal(m.velocity(0.0)[1], 0.0)


def test_arrays_round_trip_gives_identical_motion() -> None:
    times = np.array([0.0, 0.5, 1.5])
    m = PrescribedMotion(
        times, [[0, 0, 0], [1, 0, 0], [1, 1, 0]], Rotation.random(3, random_state=1).as_quat()
    )
    m2 = PrescribedMotion.from_arrays(m.to_arrays())
    tq = np.linspace(-0.1, 1.6, 11)
    for a, b in zip(m.poses(tq) + m.velocities(tq), m2.poses(tq) + m2.velocities(tq), strict=True):
        np.testing.assert_array_equal(a, b)


def test_quaternion_to_matrix_matches_scipy() -> None:
    r = Rotation.random(random_state=5)
    np.testing.assert_allclose(quaternion_to_matrix(r.as_quat(scalar_first=True)), r.as_matrix(), atol=1e-14)


@pytest.mark.parametrize(
    ("times", "positions", "quats", "field"),
    [
        ([0.0, 1.0, 1.0], np.zeros((3, 3)), np.tile([1.0, 0, 0, 0], (3, 1)), "times[2]"),
        ([0.0, np.nan], np.zeros((2, 3)), np.tile([1.0, 0, 0, 0], (2, 1)), "times"),
        ([0.0, 1.0], np.zeros((3, 3)), np.tile([1.0, 0, 0, 0], (2, 1)), "positions"),
        ([0.0, 1.0], [[0, 0, 0], [np.inf, 0, 0]], np.tile([1.0, 0, 0, 0], (2, 1)), "positions"),
        ([0.0, 1.0], np.zeros((2, 3)), [[1.0, 0, 0, 0], [0, 0, 0, 0]], "quaternions"),
        ([0.0, 1.0], np.zeros((2, 3)), np.zeros((2, 3)), "quaternions"),
    ],
)
def test_bad_tables_are_rejected(times, positions, quats, field) -> None:
    with pytest.raises(InputError) as info:
        PrescribedMotion(times, positions, quats)
    assert info.value.field == field


def test_bad_callables_are_rejected() -> None:
    with pytest.raises(InputError):
        PrescribedMotion.from_callable(3.0)
    with pytest.raises(InputError):
        PrescribedMotion.from_callable(lambda t: (0, 0), fd_step=0.0)
    m = PrescribedMotion.from_callable(lambda t: ([0.0, 0.0], [1.0, 0, 0, 0]))
    with pytest.raises(InputError, match="position"):
        m.pose(0.0)


def test_compiled_evaluator_equals_scipy_splines() -> None:
    rng = np.random.default_rng(21)
    times = np.cumsum(rng.uniform(0.05, 0.3, 12))
    m = PrescribedMotion(times, rng.normal(size=(12, 3)), Rotation.random(12, random_state=22).as_quat())
    tq = np.concatenate([[times[0] - 1.0, times[-1] + 1.0], times, rng.uniform(times[0], times[-1], 50)])
    pos, quat = m.poses(tq)  # scipy CubicSpline / RotationSpline
    vel, omega = m.velocities(tq)
    for k, t in enumerate(tq):
        x, q = m.pose(t)  # compiled piecewise-polynomial evaluator
        v, w = m.velocity(t)
        np.testing.assert_allclose(x, pos[k], atol=1e-12)
        np.testing.assert_allclose(q, quat[k], atol=1e-12)
        np.testing.assert_allclose(v, vel[k], atol=1e-10)
        np.testing.assert_allclose(w, omega[k], atol=1e-10)


def test_tabulate_a_callable() -> None:
    rate = 0.9

    def func(t: float):
        return (np.sin(t), 0.0, 0.0), (np.cos(rate * t / 2), 0.0, np.sin(rate * t / 2), 0.0)

    table = PrescribedMotion.from_callable(func).tabulate(0.0, 2.0, 81)
    assert table.is_tabulated and table.to_arrays()["times"].size == 81
    v, w = table.velocity(0.77)
    np.testing.assert_allclose(w, [0.0, rate, 0.0], atol=1e-9)
    np.testing.assert_allclose(v[0], np.cos(0.77), atol=1e-6)  # cubic spline of sin, h = 0.025
    with pytest.raises(InputError):
        table.tabulate(1.0, 0.0, 5)


def test_callable_window_equals_one_time_at_a_time_and_the_analytic_rate() -> None:
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    rate, v0 = 1.7, np.array([0.3, -0.4, 0.2])

    def func(t: float):
        return v0 * t + 0.01 * np.sin(t), _axis_angle_quat(axis, rate * t)[0] * 3.0  # not normalised

    m = PrescribedMotion.from_callable(func)
    times = np.linspace(0.0, 0.5, 41)
    pos, q = m.poses(times)
    v, w = m.velocities(times)
    for k, t in enumerate(times):  # a window gives the bits of single evaluations
        p1, q1 = m.pose(t)
        v1, w1 = m.velocity(t)
        np.testing.assert_array_equal(pos[k], p1)
        np.testing.assert_array_equal(q[k], q1)
        np.testing.assert_array_equal(v[k], v1)
        np.testing.assert_array_equal(w[k], w1)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(v, v0 + 0.01 * np.cos(times)[:, None], atol=1e-8)
    np.testing.assert_allclose(w, np.tile(rate * axis, (times.size, 1)), atol=1e-8)


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        (lambda t: ([0.0, 0.0, np.nan], [1.0, 0, 0, 0]), "position"),
        (lambda t: ([0.0, 0.0, 0.0], [0.0, 0, 0, 0]), "quaternion"),
        (lambda t: ([0.0, 0.0], [1.0, 0, 0, 0]), "position"),
        (lambda t: ([0.0, 0.0, 0.0], [1.0, 0, 0]), "quaternion"),
        (lambda t: 5.0, "return"),
    ],
)
def test_a_bad_callable_value_in_a_window_names_its_time(bad, match) -> None:
    def func(t: float):
        return bad(t) if t > 0.25 else ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])

    m = PrescribedMotion.from_callable(func)
    with pytest.raises(InputError, match=match) as info:
        m.poses(np.linspace(0.0, 0.5, 5))
    if match != "return":
        assert "0.375" in info.value.field  # the first bad time of the window
