"""The analytic bucket-force model (wheelloader.shovel.force_model) against independent truths:
the fundamental earthmoving equation it reduces to (Reece 1964), the wedge's statics, its exact
scaling laws, and a hand calculation with plain math (SI units)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from wheelloader.bucket import CLASS_NAMES, Machine, load_class
from wheelloader.calibration.material import BucketInteraction, CalibrationRecord, load_bulk_material
from wheelloader.constants import GRAVITY
from wheelloader.errors import InputError
from wheelloader.shovel.earthmoving import fundamental_earthmoving
from wheelloader.shovel.force_model import (
    DEFAULT_SOLID_FRACTION,
    SHARE_KEYS,
    bucket_force,
    force_along_insertion,
    material_parameters,
)

DELTA = math.degrees(math.atan(0.5))  # 26.565 deg: the example ore on steel
KW = dict(bulk_density=1850.0, friction_angle_deg=38.0, wall_friction_angle_deg=DELTA, face_angle_deg=38.0)
BLADE = dict(payload=False, floor=False, side_plates=False)
FIELDS = (
    "insertion_N",
    "floor_N",
    "payload_weight_N",
    "wall_friction_N",
    "failure_surface_N",
    "shovel_force_N",
    "vertical_force_N",
)


@pytest.fixture(scope="module")
def m5():
    return load_class("5t")


def _strike_rake(machine) -> float:
    tip, top = machine.bucket.cutting_edge, machine.bucket.top_edge
    return math.degrees(math.atan2(top[1] - tip[1], tip[0] - top[0]))


# ---------------------------------------------------------------- plain-math truths (tests only)
def _n_gamma(beta: float, alpha: float, phi: float, delta: float) -> float:
    """N_gamma of the fundamental earthmoving equation (Reece 1964), angles in rad."""
    D = math.cos(alpha + delta) + math.sin(alpha + delta) / math.tan(beta + phi)
    return (1 / math.tan(alpha) + 1 / math.tan(beta)) / (2 * D) if D > 0 else math.inf


def _beta_star(alpha: float, phi: float, delta: float) -> float:
    """The failure angle [rad] minimising N_gamma: a golden-section search over (0, pi - a - d - p)
    brackets it, bisection on the sign of dN_gamma/dbeta (by the quotient rule) pins it."""
    lo, hi = 1e-6, math.pi - alpha - delta - phi - 1e-6
    g = (math.sqrt(5) - 1) / 2
    for _ in range(20):  # bracket to ~1e-4 of the range, far above N_gamma's flat bottom
        a, b = hi - g * (hi - lo), lo + g * (hi - lo)
        if _n_gamma(a, alpha, phi, delta) < _n_gamma(b, alpha, phi, delta):
            hi = b
        else:
            lo = a

    def dn(beta: float) -> float:  # numerator of dN/dbeta: u' D - u D'
        u, du = 1 / math.tan(alpha) + 1 / math.tan(beta), -1 / math.sin(beta) ** 2
        D = math.cos(alpha + delta) + math.sin(alpha + delta) / math.tan(beta + phi)
        dD = -math.sin(alpha + delta) / math.sin(beta + phi) ** 2
        return du * D - u * dD

    assert dn(lo) < 0 < dn(hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if dn(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def _surface(x: float, tan_t: float, height: float) -> float:
    return min(x * tan_t, height) if x > 0 else 0.0


def _chains(poly: np.ndarray):
    """Lower and upper boundary z(x) of a convex polygon (x-sorted vertex lists)."""
    i0, i1 = int(np.argmin(poly[:, 0])), int(np.argmax(poly[:, 0]))
    n = len(poly)
    a = [poly[(i0 + k) % n] for k in range((i1 - i0) % n + 1)]
    b = [poly[(i1 + k) % n] for k in range((i0 - i1) % n + 1)][::-1]
    ca, cb = np.array(a), np.array(b)
    mean_a = np.interp(poly[:, 0].mean(), ca[:, 0], ca[:, 1])
    mean_b = np.interp(poly[:, 0].mean(), cb[:, 0], cb[:, 1])
    return (ca, cb) if mean_a < mean_b else (cb, ca)


def _plate_integral_by_slices(outline: np.ndarray, tan_t: float, height: float) -> float:
    """integral over a convex polygon (world x-z) of (s(x) - z)+ dA, by vertical slices: the
    slice integral is piecewise quadratic in x, Simpson's rule between its kinks is exact."""
    lower, upper = _chains(outline)
    kinks = set(outline[:, 0].tolist()) | {0.0}
    if math.isfinite(height):
        kinks.add(height / tan_t)
    for p, q in zip(outline, np.roll(outline, -1, axis=0), strict=True):
        dx, dz = q[0] - p[0], q[1] - p[1]
        if abs(dz - dx * tan_t) > 1e-15:  # edge meets the face line z = x tan(theta)
            t = (p[0] * tan_t - p[1]) / (dz - dx * tan_t)
            if 0 <= t <= 1:
                kinks.add(p[0] + t * dx)
        if math.isfinite(height) and abs(dz) > 1e-15:  # edge meets the level top z = H
            t = (height - p[1]) / dz
            if 0 <= t <= 1:
                kinks.add(p[0] + t * dx)
    xs = sorted(x for x in kinks if outline[:, 0].min() <= x <= outline[:, 0].max())

    def slice_(x: float) -> float:
        s = _surface(x, tan_t, height)
        lo = float(np.interp(x, lower[:, 0], lower[:, 1]))
        up = min(float(np.interp(x, upper[:, 0], upper[:, 1])), s)
        return (up - lo) * (s - 0.5 * (up + lo)) if up > lo else 0.0

    total = 0.0
    for a, b in zip(xs[:-1], xs[1:], strict=True):
        total += (b - a) / 6 * (slice_(a) + 4 * slice_(0.5 * (a + b)) + slice_(b))
    return total


def _edge_integral_by_pieces(L: float, alpha: float, length: float, tan_t: float, height: float) -> float:
    """integral of (s - z)+ along the straight strike line from the tip (L, 0) up at alpha."""
    c, s = math.cos(alpha), math.sin(alpha)

    def g(u: float) -> float:
        return max(_surface(L - u * c, tan_t, height) - u * s, 0.0)

    us = {0.0, length, L * tan_t / (s + c * tan_t)}
    if math.isfinite(height):
        us |= {(L - height / tan_t) / c, height / s}
    us = sorted(u for u in us if 0 <= u <= length)
    return sum((b - a) * 0.5 * (g(a) + g(b)) for a, b in zip(us[:-1], us[1:], strict=True))


def _hand(machine, L: float, rho: float, phi_d: float, delta_d: float, theta_d: float, height: float) -> dict:
    """The model's forces at one depth computed from the module doc's formulas with plain math."""
    b = machine.bucket
    w, t = machine.bucket_width, machine.config.bucket.plate_thickness
    tip, top = b.cutting_edge, b.top_edge
    alpha = math.atan2(top[1] - tip[1], tip[0] - top[0])
    phi, delta, theta = map(math.radians, (phi_d, delta_d, theta_d))
    tan_t, mu = math.tan(theta), math.tan(delta)
    beta = _beta_star(alpha, phi, delta)
    d = min(L * tan_t, height)
    F = rho * GRAVITY * d**2 * _n_gamma(beta, alpha, phi, delta) * w
    H, V = F * math.sin(alpha + delta), F * math.cos(alpha + delta)
    kp = (1 + math.sin(phi)) / (1 - math.sin(phi))
    k0 = 1 - math.sin(phi)
    strike = math.hypot(*(top - tip))
    edge = _edge_integral_by_pieces(L, alpha, strike, tan_t, height)
    swept = 0.5 * L * L * tan_t if L * tan_t <= height else height * L - height**2 / (2 * tan_t)
    weight = rho * GRAVITY * min(swept * w, b.capacity.heaped_m3)
    outline = b.inner_profile - tip + np.array([L, 0.0])  # closed by the strike line
    plate = _plate_integral_by_slices(outline, tan_t, height)
    f1 = H * math.cos(phi) * math.sin(beta) / math.sin(beta + phi) + 2 * kp * rho * GRAVITY * t * edge
    f5 = H * math.sin(phi) * math.cos(beta) / math.sin(beta + phi)
    f2, f3 = mu * max(V, 0.0), mu * weight
    f4 = 4 * mu * k0 * rho * GRAVITY * plate
    return {
        "insertion_N": f1,
        "floor_N": f2,
        "payload_weight_N": f3,
        "wall_friction_N": f4,
        "failure_surface_N": f5,
        "shovel_force_N": f1 + f2 + f3 + f4 + f5,
        "vertical_force_N": V + weight,
        "rake_deg": math.degrees(alpha),
        "beta_deg": math.degrees(beta),
    }


# ---------------------------------------------------------------- limits
@pytest.mark.parametrize("cls", ["3t", "5t", "35t"])
@pytest.mark.parametrize("L", [0.3, 1.156, 2.0])
def test_blade_case_equals_the_fundamental_earthmoving_equation(cls, L):
    machine = load_class(cls)
    res = bucket_force(machine, L, **KW, **BLADE)
    d = L * math.tan(math.radians(KW["face_angle_deg"]))
    fee = fundamental_earthmoving(d, machine.bucket_width, _strike_rake(machine), 38.0, DELTA, 1850.0)
    assert res.shovel_force_N == pytest.approx(fee.horizontal_N, rel=1e-12)
    assert res.insertion_N + res.failure_surface_N == pytest.approx(fee.horizontal_N, rel=1e-12)
    assert res.vertical_force_N == pytest.approx(fee.vertical_N, rel=1e-12)
    assert res.floor_N == res.payload_weight_N == res.wall_friction_N == 0.0
    assert res.inputs["failure_angle_deg"] == pytest.approx(fee.failure_angle_deg, abs=1e-6)


def test_blade_case_at_a_given_rake_and_a_capped_pile(m5):
    """With a level top at H_p the cutting depth is H_p once the edge passes the crest."""
    res = bucket_force(m5, 2.0, **KW, **BLADE, rake_angle_deg=60.0, pile_height=0.7)
    fee = fundamental_earthmoving(0.7, m5.bucket_width, 60.0, 38.0, DELTA, 1850.0)
    assert res.shovel_force_N == pytest.approx(fee.horizontal_N, rel=1e-12)
    assert res.vertical_force_N == pytest.approx(fee.vertical_N, rel=1e-12)


def test_wedge_split_obeys_the_statics_of_the_failure_wedge(m5):
    """F1 (normal) and F5 (friction) are the failure plane's reaction: T = N tan(phi), and the
    vertical balance of the wedge gives its weight rho g d^2 (cot alpha + cot beta) / 2 w."""
    res = bucket_force(m5, 0.9, **KW, **BLADE)
    a, b, phi = (
        math.radians(x) for x in (res.inputs["rake_angle_deg"], res.inputs["failure_angle_deg"], 38.0)
    )
    N = res.insertion_N / math.sin(b)
    T = res.failure_surface_N / math.cos(b)
    assert T == pytest.approx(N * math.tan(phi), rel=1e-12)
    d = res.inputs["cutting_depth"]
    weight = 1850.0 * GRAVITY * d * d * (1 / math.tan(a) + 1 / math.tan(b)) / 2 * m5.bucket_width
    # wedge: blade pushes it up by V, the ground below the plane by N cos(beta) - T sin(beta)
    assert res.vertical_force_N + N * math.cos(b) - T * math.sin(b) == pytest.approx(weight, rel=1e-9)


def test_zero_wall_friction_removes_the_friction_terms(m5):
    res = bucket_force(m5, 1.156, **{**KW, "wall_friction_angle_deg": 0.0})
    assert res.wall_friction_N == 0.0
    assert res.payload_weight_N == 0.0
    assert res.floor_N == 0.0
    # what is left: the wedge at delta = 0 plus the side plates' edges (passive, frictionless)
    blade = bucket_force(m5, 1.156, **{**KW, "wall_friction_angle_deg": 0.0}, **BLADE)
    d = 1.156 * math.tan(math.radians(38.0))
    fee = fundamental_earthmoving(d, m5.bucket_width, _strike_rake(m5), 38.0, 0.0, 1850.0)
    assert blade.shovel_force_N == pytest.approx(fee.horizontal_N, rel=1e-12)
    hand = _hand(m5, 1.156, 1850.0, 38.0, 0.0, 38.0, math.inf)
    assert res.shovel_force_N == pytest.approx(hand["shovel_force_N"], rel=1e-9)


def test_zero_insertion_gives_zero_force(m5):
    res = bucket_force(m5, 0.0, **KW)
    assert [getattr(res, f) for f in FIELDS] == [0.0] * len(FIELDS)
    assert res.shares == dict.fromkeys(SHARE_KEYS, 0.0)


def test_a_wedge_that_lifts_the_bucket_leaves_the_floor_unloaded(m5):
    """alpha + delta > 90 deg: V = F cos(alpha + delta) < 0, so F2 = mu_w max(V, 0) = 0."""
    res = bucket_force(m5, 0.8, **KW, rake_angle_deg=80.0)
    blade = bucket_force(m5, 0.8, **KW, rake_angle_deg=80.0, **BLADE)
    assert blade.vertical_force_N < 0
    assert res.floor_N == 0.0
    w_p = res.inputs["payload_weight_total_N"]
    assert w_p == pytest.approx(
        1850.0 * GRAVITY * 0.5 * 0.8**2 * math.tan(math.radians(38)) * 2.88, rel=1e-12
    )
    assert res.vertical_force_N == pytest.approx(blade.vertical_force_N + w_p, rel=1e-12)


# ---------------------------------------------------------------- scaling
@pytest.mark.parametrize("blade", [True, False])
def test_wedge_force_grows_as_depth_squared(m5, blade):
    """F1 + F5 ~ L^2 (cohesionless wedge, side-plate edges: length and depth both ~ L)."""
    opts = BLADE if blade else {}
    f = [
        (lambda r: r.insertion_N + r.failure_surface_N)(bucket_force(m5, L, **KW, **opts)) for L in (0.4, 0.8)
    ]
    exponent = math.log(f[1] / f[0]) / math.log(2.0)
    assert exponent == pytest.approx(2.0, rel=1e-9)


def _widened(machine, factor: float) -> Machine:
    cfg = machine.config
    bucket = cfg.bucket.model_copy(update={"inner_width": cfg.bucket.inner_width * factor})
    return Machine(cfg.model_copy(update={"bucket": bucket}))


def test_force_proportional_to_bucket_width(m5):
    """Wedge, floor and payload are per unit width (payload below capacity); the side plates are
    two whatever the width."""
    wide = _widened(m5, 1.5)
    a = bucket_force(m5, 0.9, **KW, side_plates=False)
    b = bucket_force(wide, 0.9, **KW, side_plates=False)
    assert b.inputs["payload_volume"] < b.inputs["heaped_capacity"]
    for f in FIELDS:
        assert getattr(b, f) == pytest.approx(1.5 * getattr(a, f), rel=1e-12), f
    full_a, full_b = bucket_force(m5, 0.9, **KW), bucket_force(wide, 0.9, **KW)
    assert full_b.wall_friction_N == pytest.approx(full_a.wall_friction_N, rel=1e-12)


@pytest.mark.parametrize("L", [0.6, 1.156, 3.0])
def test_force_proportional_to_bulk_density(m5, L):
    a = bucket_force(m5, L, **KW, pile_height=1.2)
    b = bucket_force(m5, L, **{**KW, "bulk_density": 2 * KW["bulk_density"]}, pile_height=1.2)
    for f in FIELDS:
        assert getattr(b, f) == pytest.approx(2.0 * getattr(a, f), rel=1e-12), f
    assert b.shares == pytest.approx(a.shares, rel=1e-12)


# ---------------------------------------------------------------- hand calculation
@pytest.mark.parametrize(
    ("cls", "L", "height"),
    [("5t", 1.156, math.inf), ("5t", 1.6, 0.7), ("5t", 0.5, math.inf), ("35t", 1.013 * 2.139892, math.inf)],
)
def test_hand_calculation(cls, L, height):
    machine = load_class(cls)
    res = bucket_force(machine, L, **KW, pile_height=None if math.isinf(height) else height)
    hand = _hand(machine, L, 1850.0, 38.0, DELTA, 38.0, height)
    for f in FIELDS:
        assert getattr(res, f) == pytest.approx(hand[f], rel=1e-9), f
    assert res.inputs["rake_angle_deg"] == pytest.approx(hand["rake_deg"], rel=1e-12)
    assert res.inputs["failure_angle_deg"] == pytest.approx(hand["beta_deg"], abs=1e-6)


def test_payload_is_bounded_by_the_heaped_capacity(m5):
    res = bucket_force(m5, 3.5, **KW)
    heaped = m5.bucket.capacity.heaped_m3
    assert 0.5 * 3.5**2 * math.tan(math.radians(38)) * m5.bucket_width > heaped
    assert res.inputs["payload_volume"] == pytest.approx(heaped, rel=1e-12)
    assert res.payload_weight_N == pytest.approx(0.5 * 1850.0 * GRAVITY * heaped, rel=1e-12)


# ---------------------------------------------------------------- shares and the array form
@pytest.mark.parametrize("cls", CLASS_NAMES)
def test_shares_sum_to_one(cls):
    machine = load_class(cls)
    for L, h in ((0.4 * machine.bucket_depth, None), (1.013 * machine.bucket_depth, None), (2.5, 1.0)):
        res = bucket_force(machine, L, **KW, pile_height=h)
        assert sum(res.shares.values()) == pytest.approx(1.0, abs=1e-12)
        assert res.shares["F5_failure_surface"] == pytest.approx(res.failure_surface_N / res.shovel_force_N)


def test_force_along_insertion_equals_pointwise_bucket_force(m5):
    depths = np.array([0.0, 0.2, 0.7, 1.156, 1.9, 3.5])
    for opts in ({}, {"pile_height": 0.9}, {"rake_angle_deg": 70.0, "floor": False}):
        arrays = force_along_insertion(m5, depths, **KW, **opts)
        for i, L in enumerate(depths):
            res = bucket_force(m5, float(L), **KW, **opts)
            assert arrays["insertion_depth"][i] == L
            for f in FIELDS:
                assert arrays[f][i] == pytest.approx(getattr(res, f), rel=1e-13, abs=1e-9), (f, L, opts)
            assert arrays["payload_volume"][i] == pytest.approx(res.inputs["payload_volume"], rel=1e-13)
    grid = force_along_insertion(m5, depths.reshape(2, 3), **KW)
    assert grid["shovel_force_N"].shape == (2, 3)
    assert grid["shovel_force_N"][1, 0] == pytest.approx(
        bucket_force(m5, 1.156, **KW).shovel_force_N, rel=1e-13
    )


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("field", "kwargs"),
    [
        ("insertion_depth", {"insertion_depth": -0.1}),
        ("insertion_depth", {"insertion_depth": math.nan}),
        ("bulk_density", {"bulk_density": 0.0}),
        ("friction_angle_deg", {"friction_angle_deg": 90.0}),
        ("friction_angle_deg", {"friction_angle_deg": 0.0}),
        ("wall_friction_angle_deg", {"wall_friction_angle_deg": -1.0}),
        ("face_angle_deg", {"face_angle_deg": 95.0}),
        ("pile_height", {"pile_height": 0.0}),
        ("rake_angle_deg", {"rake_angle_deg": 120.0}),
        (
            "rake_angle_deg + wall_friction_angle_deg + friction_angle_deg",
            {"rake_angle_deg": 90.0, "friction_angle_deg": 60.0, "wall_friction_angle_deg": 35.0},
        ),
        ("payload", {"payload": "yes"}),
    ],
)
def test_bad_input_is_an_input_error(m5, field, kwargs):
    args = {"insertion_depth": 1.0, **KW, **kwargs}
    with pytest.raises(InputError) as err:
        bucket_force(m5, **args)
    assert err.value.field == field


def test_bad_machine_and_bad_array_are_input_errors(m5):
    with pytest.raises(InputError) as err:
        bucket_force(object(), 1.0, **KW)
    assert err.value.field == "machine"
    with pytest.raises(InputError) as err:
        force_along_insertion(m5, np.array([0.5, -1.0]), **KW)
    assert err.value.field == "insertion" and err.value.value == -1.0


# ---------------------------------------------------------------- material parameters
def test_material_parameters_from_the_material_file():
    ore = load_bulk_material("examples/materials/ore.yaml")
    p = material_parameters(ore)
    assert p["wall_friction_angle_deg"] == pytest.approx(math.degrees(math.atan(0.5)), rel=1e-12)
    assert p["bulk_density"] == pytest.approx(DEFAULT_SOLID_FRACTION * 3200.0, rel=1e-12)
    assert p["face_angle_deg"] == 38.0  # the heap's fallback face (PileSpec default)
    assert p["friction_angle_deg"] == 38.0
    assert set(p) == {"wall_friction_angle_deg", "bulk_density", "face_angle_deg", "friction_angle_deg"}
    assert bucket_force(load_class("5t"), 1.0, **p).shovel_force_N > 0


def test_material_parameters_prefer_bucket_section_calibration_and_pile():
    ore = load_bulk_material("examples/materials/ore.yaml")
    rec = CalibrationRecord(
        method="bayes",
        targets={"repose_angle_deg": 36.0, "bulk_density_kg_m3": 1800.0},
        simulated={},
        dem_runs=1,
        converged=True,
    )
    cal = ore.model_copy(update={"bucket": BucketInteraction(static_friction=0.7), "calibrated": rec})
    p = material_parameters(cal)
    assert p["wall_friction_angle_deg"] == pytest.approx(math.degrees(math.atan(0.7)), rel=1e-12)
    assert p["bulk_density"] == 1800.0
    assert p["face_angle_deg"] == 36.0
    assert p["friction_angle_deg"] == 36.0
    pile = SimpleNamespace(
        bulk_density=1962.0, face_angle_deg=37.2, height=1.3, spec=SimpleNamespace(shape="heap")
    )
    q = material_parameters(cal, pile)
    assert (q["bulk_density"], q["face_angle_deg"], q["pile_height"], q["friction_angle_deg"]) == (
        1962.0,
        37.2,
        1.3,
        37.2,
    )
    bank = SimpleNamespace(
        bulk_density=1962.0, face_angle_deg=79.0, height=0.7, spec=SimpleNamespace(shape="bank")
    )
    assert material_parameters(cal, bank)["friction_angle_deg"] == 36.0  # a bank's face is no repose angle
    assert material_parameters(cal, bank, friction_angle_deg=42.8)["friction_angle_deg"] == 42.8
    with pytest.raises(InputError):
        material_parameters(cal, friction_angle_deg=95.0)


# ---------------------------------------------------------------- the paper's case (report)
def test_paper_5t_and_35t_sanity(capsys):
    """Printed for the record; the model is not tuned to the paper. Truth asserted: Eq. 1 with the
    paper's K = 4.7318 reproduces its measured 160 kN at L = 1.156 m, B = 2.88 m (PAPER section 3),
    and the model lies within a factor 2 of it (same order: the wedge of the earthmoving equation)."""
    kw = dict(
        bulk_density=1850.0, friction_angle_deg=38.0, wall_friction_angle_deg=DELTA, face_angle_deg=38.0
    )
    m5, m35 = load_class("5t"), load_class("35t")
    r5 = bucket_force(m5, 1.156, **kw)
    L35 = 1.013 * m35.bucket_depth
    r35 = bucket_force(m35, L35, **kw)
    emp5 = 9.8 * 4.7318 * 1.156**1.25 * 2.88 * 1e3
    emp35 = 9.8 * 4.7318 * L35**1.25 * m35.bucket_width * 1e3
    with capsys.disabled():
        for name, r, emp in (("5t", r5, emp5), ("35t", r35, emp35)):
            parts = ", ".join(f"{k} {v:.3f}" for k, v in r.shares.items())
            print(
                f"\n{name}: L = {r.insertion_depth:.4f} m, model {r.shovel_force_N / 1e3:.1f} kN "
                f"(vertical {r.vertical_force_N / 1e3:.1f} kN; {parts}), Eq. 1 {emp / 1e3:.1f} kN"
            )
        print(f"5t measured (paper) 160 kN: model / measured = {r5.shovel_force_N / 160e3:.3f}")
    assert emp5 == pytest.approx(160e3, rel=1e-3)
    assert 0.5 < r5.shovel_force_N / 160e3 < 2.0
    assert 0.5 < r35.shovel_force_N / emp35 < 2.0
