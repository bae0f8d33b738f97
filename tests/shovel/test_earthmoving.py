"""The fundamental earthmoving equation against the worked check of REFERENCES.md, its exact
d^2 scaling for a cohesionless soil, Rankine's passive limit, and bad input refused."""

from __future__ import annotations

import math

import pytest

from wheelloader.constants import GRAVITY
from wheelloader.errors import InputError
from wheelloader.shovel.earthmoving import EarthmovingResult, earthmoving_factors, fundamental_earthmoving


def test_worked_check_of_the_references():
    # REFERENCES.md "Earthmoving": alpha 60, delta 20, phi 35 deg, d 0.5 m, w 1 m, rho 1800, c = 0
    r = fundamental_earthmoving(0.5, 1.0, 60.0, 35.0, 20.0, 1800.0)
    assert isinstance(r, EarthmovingResult)
    assert round(r.failure_angle_deg, 1) == 28.1
    assert round(r.N_gamma, 2) == 1.82
    assert round(r.force_N / 1e3, 2) == 8.03
    assert round(r.horizontal_N / 1e3, 2) == 7.91
    assert round(r.vertical_N / 1e3, 2) == 1.39
    # the components are those of F at alpha + delta from the vertical
    assert math.hypot(r.horizontal_N, r.vertical_N) == pytest.approx(r.force_N, rel=1e-12)
    # beta* is a minimum: neighbouring failure planes need more force
    for db in (-0.5, 0.5):
        assert earthmoving_factors(r.failure_angle_deg + db, 60.0, 35.0, 20.0)[0] > r.N_gamma
    d = r.to_dict()
    assert set(d) == {
        "failure_angle_deg",
        "N_gamma",
        "N_c",
        "N_a",
        "N_q",
        "force_N",
        "horizontal_N",
        "vertical_N",
    }


@pytest.mark.parametrize("alpha, phi, delta", [(60.0, 35.0, 20.0), (90.0, 30.0, 15.0), (45.0, 40.0, 25.0)])
def test_force_is_proportional_to_depth_squared_without_cohesion(alpha, phi, delta):
    base = fundamental_earthmoving(0.1, 0.7, alpha, phi, delta, 1700.0)
    for k in (0.5, 2.0, 3.7):
        r = fundamental_earthmoving(0.1 * k, 0.7, alpha, phi, delta, 1700.0)
        assert r.force_N == pytest.approx(base.force_N * k * k, rel=1e-9)
        assert r.horizontal_N == pytest.approx(base.horizontal_N * k * k, rel=1e-9)
        assert r.failure_angle_deg == pytest.approx(base.failure_angle_deg, abs=1e-6)


@pytest.mark.parametrize("phi", [20.0, 30.0, 38.0, 45.0])
def test_rankine_passive_limit_of_a_smooth_vertical_wall(phi):
    d, w, rho = 0.4, 1.3, 1850.0
    r = fundamental_earthmoving(d, w, 90.0, phi, 0.0, rho)
    kp = math.tan(math.radians(45.0 + 0.5 * phi)) ** 2
    assert r.horizontal_N == pytest.approx(0.5 * rho * GRAVITY * d * d * w * kp, rel=1e-9)
    assert r.failure_angle_deg == pytest.approx(45.0 - 0.5 * phi, abs=1e-4)
    assert r.vertical_N == pytest.approx(0.0, abs=1e-9 * r.force_N)


def test_cohesion_adhesion_and_surcharge_add_their_terms():
    base = fundamental_earthmoving(0.3, 1.0, 60.0, 30.0, 20.0, 1800.0)
    more = fundamental_earthmoving(
        0.3, 1.0, 60.0, 30.0, 20.0, 1800.0, cohesion=5e3, adhesion=1e3, surcharge=2e3
    )
    assert more.force_N > base.force_N
    # at its own beta*, the force is the sum of the four terms
    expect = (
        1800.0 * GRAVITY * 0.09 * more.N_gamma
        + 5e3 * 0.3 * more.N_c
        + 1e3 * 0.3 * more.N_a
        + 2e3 * 0.3 * more.N_q
    )
    assert more.force_N == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize(
    "field, kwargs",
    [
        ("depth", dict(depth=0.0)),
        ("depth", dict(depth=-0.1)),
        ("depth", dict(depth=float("nan"))),
        ("width", dict(width=0.0)),
        ("rake_angle_deg", dict(rake_angle_deg=0.0)),
        ("rake_angle_deg", dict(rake_angle_deg=95.0)),
        ("friction_angle_deg", dict(friction_angle_deg=0.0)),
        ("friction_angle_deg", dict(friction_angle_deg=90.0)),
        ("wall_friction_angle_deg", dict(wall_friction_angle_deg=-1.0)),
        ("wall_friction_angle_deg", dict(wall_friction_angle_deg=90.0)),
        ("bulk_density", dict(bulk_density=0.0)),
        ("cohesion", dict(cohesion=-1.0)),
        ("adhesion", dict(adhesion=-1.0)),
        ("surcharge", dict(surcharge=-1.0)),
        ("depth", dict(depth="deep")),
    ],
)
def test_bad_input_raises_input_error_naming_the_field(field, kwargs):
    args = dict(
        depth=0.5,
        width=1.0,
        rake_angle_deg=60.0,
        friction_angle_deg=35.0,
        wall_friction_angle_deg=20.0,
        bulk_density=1800.0,
    )
    args.update(kwargs)
    with pytest.raises(InputError) as err:
        fundamental_earthmoving(**args)
    assert err.value.field == field
    assert field in str(err.value) and "allowed" in str(err.value)


def test_no_failure_wedge_when_the_angles_sum_past_180():
    with pytest.raises(InputError, match="180"):
        fundamental_earthmoving(0.5, 1.0, 90.0, 60.0, 45.0, 1800.0)
