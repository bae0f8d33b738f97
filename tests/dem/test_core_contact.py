"""Contact-law kernels and material / interaction validation against the closed-form formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference_laws as ref

from wheelloader.dem import contact as c
from wheelloader.errors import InputError


def test_material_moduli_relation():
    m = c.Material("ore", density=2700.0, poisson_ratio=0.25, shear_modulus=1e7)
    assert m.youngs_modulus == pytest.approx(2.5e7)  # E = 2 G (1 + nu)
    s = c.Material("steel", density=7850.0, poisson_ratio=0.3, youngs_modulus=2e11)
    assert s.shear_modulus == pytest.approx(2e11 / 2.6)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(density=-1.0, poisson_ratio=0.3, shear_modulus=1e7), "density"),
        (dict(density=1000.0, poisson_ratio=0.5, shear_modulus=1e7), "poisson_ratio"),
        (dict(density=1000.0, poisson_ratio=-1.0, shear_modulus=1e7), "poisson_ratio"),
        (dict(density=1000.0, poisson_ratio=0.3), "shear_modulus"),
        (dict(density=1000.0, poisson_ratio=0.3, youngs_modulus=float("nan")), "youngs_modulus"),
        (dict(density=1000.0, poisson_ratio=0.3, youngs_modulus=1e7, shear_modulus=1e7), "youngs_modulus"),
    ],
)
def test_material_rejects_bad_values(kwargs, field):
    with pytest.raises(InputError, match=field):
        c.Material("x", **kwargs)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(restitution=0.0, static_friction=0.5), "restitution"),
        (dict(restitution=1.2, static_friction=0.5), "restitution"),
        (dict(restitution=0.5, static_friction=-0.1), "static_friction"),
        (dict(restitution=0.5, static_friction=0.5, rolling_friction=-1.0), "rolling_friction"),
        (dict(restitution=0.5, static_friction=0.5, rolling_model="type_b"), "rolling_model"),
    ],
)
def test_interaction_rejects_bad_values(kwargs, field):
    with pytest.raises(ValueError, match=field):
        c.Interaction(**kwargs)


def test_effective_moduli_match_reference_formulas():
    e1, n1, e2, n2 = 5e6, 0.3, 2e11, 0.28
    assert c.effective_youngs_modulus(e1, n1, e2, n2) == pytest.approx(
        1.0 / ((1 - n1**2) / e1 + (1 - n2**2) / e2)
    )
    # EDEM's G* equals the Mindlin form 1/G* = (2-nu_i)/G_i + (2-nu_j)/G_j with G = E/(2(1+nu))
    g1, g2 = e1 / (2 * (1 + n1)), e2 / (2 * (1 + n2))
    assert c.effective_shear_modulus(e1, n1, e2, n2) == pytest.approx(1.0 / ((2 - n1) / g1 + (2 - n2) / g2))
    assert c.effective_radius(0.01, 0.01) == pytest.approx(0.005)
    assert c.effective_radius(0.01) == 0.01
    assert c.effective_mass(2.0, 2.0) == pytest.approx(1.0)


def test_damping_ratio_and_times():
    e = 0.5
    assert c.damping_ratio(e) == pytest.approx(math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi**2))
    assert c.damping_ratio(1.0) == 0.0
    # Rayleigh time of a 5 mm glass-like sphere: pi R sqrt(rho/G)/(0.1631 nu + 0.8766)
    g = 5e6 / 2.6
    tr = c.rayleigh_time(0.005, 2500.0, g, 0.3)
    assert tr == pytest.approx(math.pi * 0.005 * math.sqrt(2500.0 / g) / (0.1631 * 0.3 + 0.8766))
    with pytest.raises(InputError, match="impact_speed"):
        c.hertz_contact_time(1.0, 1.0, 1.0, 0.0)


def test_normal_force_kernel_is_hertz_and_unclipped():
    e_star, r_star, m_star = 3e6, 0.0025, 1e-3
    d = 1e-5
    fn, fe, kn = ref.normal_force(d, 0.0, e_star, r_star, m_star, -0.2)
    assert fe == pytest.approx(4.0 / 3.0 * e_star * math.sqrt(r_star) * d**1.5, rel=1e-12)
    assert fn == pytest.approx(fe)
    assert kn == pytest.approx(4.0 / 3.0 * e_star * math.sqrt(r_star * d))
    # separating fast: the damped force is attractive, as in LIGGGHTS 3.8 (limitForce off)
    fn, fe, _ = ref.normal_force(d, 100.0, e_star, r_star, m_star, -0.2)
    gamma_n = 2.0 * math.sqrt(5.0 / 6.0) * 0.2 * math.sqrt(2.0 * e_star * math.sqrt(r_star * d) * m_star)
    assert fn == pytest.approx(fe - gamma_n * 100.0, rel=1e-12)
    assert fn < 0.0


def test_tangential_kernel_sticks_then_slides_at_coulomb_limit():
    hist = np.zeros(3)
    g_star, r_star, m_star, d, fn, mu, dt = 1e6, 0.0025, 1e-3, 1e-5, 0.1, 0.5, 1e-6
    # sticking: small displacement -> spring force -S_t xi (beta = 0: no damping)
    ft = ref.tangential_force(hist, 0.0, 0.0, 1.0, 1e-3, 0.0, 0.0, d, fn, g_star, r_star, m_star, 0.0, mu, dt)
    s_t = 8.0 * g_star * math.sqrt(r_star * d)
    assert ft[0] == pytest.approx(-s_t * 1e-9)
    assert hist[0] == pytest.approx(1e-9)
    # large slip: force magnitude equals mu F_n and the stored displacement is rescaled
    ft = ref.tangential_force(
        hist, 0.0, 0.0, 1.0, 10.0, 0.0, 0.0, d, fn, g_star, r_star, m_star, -0.2, mu, 1e-3
    )
    assert math.hypot(*ft) == pytest.approx(mu * fn, rel=1e-12)
    assert s_t * hist[0] == pytest.approx(mu * fn, rel=1e-12)
    # history in a new tangent plane: projected, its normal component removed (LIGGGHTS 3.8)
    hist[:] = (1e-6, 0.0, 1e-6)
    ref.tangential_force(hist, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, d, 1e9, g_star, r_star, m_star, 0.0, mu, dt)
    assert hist[2] == 0.0 and hist[0] == pytest.approx(1e-6, rel=1e-15)


def test_rolling_torques_cap_and_guard():
    # constant torque opposes the spin and is capped so the spin cannot flip in one step
    t = c.rolling_torque_constant(0.0, 2.0, 0.0, 1e-3, 1e-6, 1e-5)
    assert t[1] == pytest.approx(-1e-3)
    t = c.rolling_torque_constant(0.0, 1e-6, 0.0, 1e-3, 1e-6, 1e-5)
    assert t[1] == pytest.approx(-1e-6 * 1e-6 / 1e-5)  # = -I |w| / dt
    # epsd spring capped at mu_r (k_n d) R*
    hist = np.zeros(3)
    kn, fe, r_star, mu_r = 1e4, 0.1, 0.0025, 0.1
    tq = c.rolling_torque_epsd(hist, 0.0, 0.0, 1.0, 1e4, 0.0, 0.0, kn, fe, r_star, mu_r, 0.0, 1e-9, 1e-5)
    assert math.hypot(*tq) == pytest.approx(mu_r * fe * r_star)
    assert tq[0] < 0.0


def test_fused_kernel_equals_normal_then_tangential():
    h1 = np.array([1e-6, 2e-7, 0.0])
    h2 = h1.copy()
    n = np.array([0.1, 0.2, 0.97])
    n /= np.linalg.norm(n)
    vr = np.array([0.3, -0.1, -0.5])
    d, e_star, g_star, r_star, m_star, beta, mu, dt = 1e-5, 3e6, 1e6, 0.0025, 1e-3, -0.2, 0.5, 1e-5
    out = ref.hertz_mindlin(h1, *n, *vr, d, e_star, g_star, r_star, m_star, beta, mu, dt)
    vn = vr @ n
    fn, fe, kn = ref.normal_force(d, vn, e_star, r_star, m_star, beta)
    ft = ref.tangential_force(h2, *n, *(vr - vn * n), d, fn, g_star, r_star, m_star, beta, mu, dt)
    assert np.allclose(out[:3], fn * n + np.array(ft), rtol=1e-12, atol=0)
    assert np.allclose(out[6:], (fn, fe, kn), rtol=1e-12)
    assert np.allclose(h1, h2, rtol=1e-12)
