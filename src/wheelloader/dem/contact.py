"""Hertz-Mindlin (no slip) contact law with rolling resistance, as EDEM and LIGGGHTS define it.

Everything here is in SI units (m, kg, s, N, Pa). The formulas follow
``shared/REFERENCES.md`` ("Contact model"); the symbols map to the code's names as

====================  =====================================================
paper / EDEM symbol    code
====================  =====================================================
E*                     ``e_star``  1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
G*                     ``g_star``  1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j
R*                     ``r_star``  1/R* = 1/R_i + 1/R_j (wall: R* = R_i)
m*                     ``m_star``  1/m* = 1/m_i + 1/m_j (wall: m* = m_i)
beta                   ``beta``    ln e / sqrt(ln^2 e + pi^2)  (negative for e < 1)
d_n                    ``overlap`` [m]
S_n, S_t               ``s_n`` = 2 E* sqrt(R* d_n), ``s_t`` = 8 G* sqrt(R* d_n) [N/m]
mu_s, mu_r             ``mu_s`` (static friction), ``mu_r`` (rolling friction)
====================  =====================================================

Normal force (on particle i, along the unit normal ``n`` pointing from j to i)::

    F_n = 4/3 E* sqrt(R*) d^1.5 - 2 sqrt(5/6) beta sqrt(S_n m*) v_n

with ``v_n`` the normal relative velocity (negative while approaching). F_n is NOT
clipped at zero: near the end of a rebound the damping pulls slightly, exactly as in
LIGGGHTS 3.8 with its default ``limitForce off``. That is what makes the rebound
restitution equal the input e for the Hertz spring (a clipped force returns 0.325 /
0.550 / 0.902 for e = 0.2 / 0.5 / 0.9); the Coulomb limit and the EDEM-standard rolling
torque use |F_n|, as LIGGGHTS does. The tangential force acts on the accumulated
tangential displacement ``xi`` (kept per contact; every step incremented by v_t dt and
projected into the current tangent plane, as LIGGGHTS 3.8 does)::

    F_t = -S_t xi - 2 sqrt(5/6) beta sqrt(S_t m*) v_t,   |F_t| <= mu_s |F_n|

following LIGGGHTS 3.8 exactly: the tangential damping acts only while the
contact sticks; when it slides the stored displacement is rescaled so that
``S_t |xi| = mu_s F_n`` and no damping is added.

Rolling resistance models (see REFERENCES.md for the radius conventions):

* ``edem_standard`` (EDEM "Standard", Sakaguchi 1993 / Zhou 1999 model A): the
  torque on each particle is ``-mu_r F_n a_i w_i/|w_i|`` with its OWN contact
  radius ``a_i`` and OWN angular velocity ``w_i``;
* ``cdt`` (LIGGGHTS ``rolling_friction cdt``, Ai et al. 2011 type A): torque
  ``-mu_r (k_n d_n) R* w_r/|w_r|`` with the effective radius R*, the ELASTIC normal
  force ``k_n d_n = 4/3 E* sqrt(R*) d^1.5`` and the relative rolling velocity
  ``w_r = (w_i - w_j)`` minus its torsional part;
* ``epsd`` (LIGGGHTS ``epsd``, Ai et al. 2011 type C): a rolling spring
  ``k_r = 2.25 k_n mu_r^2 R*^2`` (``k_n = 4/3 E* sqrt(R* d)`` the current normal
  stiffness) on the accumulated relative rotation, capped at ``mu_r (k_n d) R*``,
  with a viscous torque ``eta_r 2 sqrt(I_r k_r) w_r`` while not fully mobilised.

The two constant-torque models are guarded against flipping the spin in one step:
a torque never exceeds what brings the (relative) spin to zero in that step.

The kernels are small ``@njit(inline="always")`` functions on scalars and 3-vectors
so the time-step loop compiles them into one body without calls. They are composed as
LAMMPS' ``pair_style granular`` composes its sub-models (LAMMPS documentation,
"pair_style granular": ``hertz/material`` normal, ``mindlin`` tangential, ``sds``/``epsd``-like
rolling): :func:`normal_hertz` (normal), :func:`tangential_mindlin` (tangential, with history
and Coulomb cap), both composed by :func:`hertz_mindlin_law`, and the one rolling dispatch
:func:`rolling_torque` over :func:`rolling_torque_constant` (EDEM standard, EDEM Theory
Reference Guide), :func:`rolling_torque_cdt` and :func:`rolling_torque_epsd` (Ai et al.,
Powder Technol. 206 (2011) 269-282). The pair, plane and mesh paths of the kernels all call
these; none writes a contact law of its own.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..errors import InputError

__all__ = [
    "Material",
    "Interaction",
    "ROLLING_MODELS",
    "ROLLING_MODEL_CODES",
    "effective_youngs_modulus",
    "effective_shear_modulus",
    "effective_radius",
    "effective_mass",
    "damping_ratio",
    "rayleigh_time",
    "hertz_restitution",
    "hertz_contact_time",
    "rolling_torque_cdt",
    "rolling_torque_constant",
    "rolling_torque_epsd",
]

#: rolling-resistance models and the integer codes used in the compiled kernels
ROLLING_MODELS = ("edem_standard", "cdt", "epsd")
ROLLING_MODEL_CODES = {name: code for code, name in enumerate(ROLLING_MODELS)}
ROLL_EDEM_STANDARD = 0
ROLL_CDT = 1
ROLL_EPSD = 2

_SQRT_5_6 = math.sqrt(5.0 / 6.0)


def _check_positive_finite(name: str, value: float, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(field=name, value=value, allowed=f"must be a number > 0 {unit}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(field=name, value=value, allowed=f"must be finite and > 0 {unit}")
    return v


@dataclass(frozen=True)
class Material:
    """A particle or wall material: density and elastic constants.

    Give either ``shear_modulus`` (as EDEM does) or ``youngs_modulus`` (as LIGGGHTS
    does); the other follows from ``E = 2 G (1 + nu)``.

    Parameters
    ----------
    name : str
        Identifier, used in the interaction table and in checkpoints.
    density : float
        Solid density [kg/m^3].
    poisson_ratio : float
        Poisson's ratio [1], allowed (-1, 0.5).
    shear_modulus : float, optional
        Shear modulus G [Pa].
    youngs_modulus : float, optional
        Young's modulus E [Pa].
    """

    name: str
    density: float
    poisson_ratio: float
    shear_modulus: float | None = None
    youngs_modulus: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(field="name", value=self.name, allowed="must be a non-empty string")
        rho = _check_positive_finite("density", self.density, "kg/m^3")
        try:
            nu = float(self.poisson_ratio)
        except (TypeError, ValueError):
            raise InputError(
                field="poisson_ratio", value=self.poisson_ratio, allowed="must be a number in (-1, 0.5)"
            ) from None
        if not (-1.0 < nu < 0.5):
            raise InputError(field="poisson_ratio", value=self.poisson_ratio, allowed="must be in (-1, 0.5)")
        g, e = self.shear_modulus, self.youngs_modulus
        if g is None and e is None:
            raise InputError(
                field="shear_modulus", value=None, allowed="give shear_modulus or youngs_modulus [Pa]"
            )
        if g is not None:
            g = _check_positive_finite("shear_modulus", g, "Pa")
        if e is not None:
            e = _check_positive_finite("youngs_modulus", e, "Pa")
        if g is None:
            g = e / (2.0 * (1.0 + nu))
        elif e is None:
            e = 2.0 * g * (1.0 + nu)
        elif not math.isclose(e, 2.0 * g * (1.0 + nu), rel_tol=1e-6):
            raise InputError(
                field="youngs_modulus",
                value=self.youngs_modulus,
                allowed=f"must equal 2 G (1 + nu) = {2.0 * g * (1.0 + nu):.6g} Pa when both moduli are given",
            )
        object.__setattr__(self, "density", rho)
        object.__setattr__(self, "poisson_ratio", nu)
        object.__setattr__(self, "shear_modulus", g)
        object.__setattr__(self, "youngs_modulus", e)

    def to_dict(self) -> dict:
        """Plain dictionary (for checkpoints and reports), SI units."""
        return {
            "name": self.name,
            "density": self.density,
            "poisson_ratio": self.poisson_ratio,
            "shear_modulus": self.shear_modulus,
            "youngs_modulus": self.youngs_modulus,
        }

    @classmethod
    def from_dict(cls, d: dict) -> Material:
        """Inverse of :meth:`to_dict` (uses the shear modulus and Poisson ratio)."""
        return cls(
            str(d["name"]),
            float(d["density"]),
            float(d["poisson_ratio"]),
            shear_modulus=float(d["shear_modulus"]),
        )


@dataclass(frozen=True)
class Interaction:
    """Pairwise contact coefficients of two materials (EDEM's interaction table).

    Parameters
    ----------
    restitution : float
        Coefficient of restitution e [1], allowed (0, 1].
    static_friction : float
        Coulomb (static) friction coefficient mu_s [1], >= 0.
    rolling_friction : float
        Rolling friction coefficient mu_r [1], >= 0 (dimensionless; the lever arm is
        the radius the model names: own radius for ``edem_standard``, R* for ``cdt``
        and ``epsd``).
    rolling_model : str
        ``"edem_standard"``, ``"cdt"`` or ``"epsd"``.
    rolling_damping : float
        Viscous rolling damping ratio eta_r [1] of ``epsd`` (LIGGGHTS
        ``coefficientRollingViscousDamping``), >= 0; ignored by the other models.

    The damping ratio is beta = ln e / sqrt(ln^2 e + pi^2), as EDEM and LIGGGHTS compute
    it; with the unclipped normal force a head-on impact rebounds with exactly e.
    """

    restitution: float
    static_friction: float
    rolling_friction: float = 0.0
    rolling_model: str = "edem_standard"
    rolling_damping: float = 0.0
    _code: int = field(default=0, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        try:
            e = float(self.restitution)
        except (TypeError, ValueError):
            raise InputError(
                field="restitution", value=self.restitution, allowed="must be in (0, 1]"
            ) from None
        if not (0.0 < e <= 1.0):
            raise InputError(field="restitution", value=self.restitution, allowed="must be in (0, 1]")
        for name in ("static_friction", "rolling_friction", "rolling_damping"):
            value = getattr(self, name)
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise InputError(field=name, value=value, allowed="must be a number >= 0") from None
            if not math.isfinite(v) or v < 0.0:
                raise InputError(field=name, value=value, allowed="must be finite and >= 0")
            object.__setattr__(self, name, v)
        if self.rolling_model not in ROLLING_MODEL_CODES:
            raise InputError(
                field="rolling_model",
                value=self.rolling_model,
                allowed=f"must be one of {', '.join(ROLLING_MODELS)}",
            )
        object.__setattr__(self, "restitution", e)
        object.__setattr__(self, "_code", ROLLING_MODEL_CODES[self.rolling_model])

    @property
    def beta(self) -> float:
        """Damping ratio [1] (<= 0): ln e / sqrt(ln^2 e + pi^2)."""
        return damping_ratio(self.restitution)

    @property
    def rolling_code(self) -> int:
        """Integer code of the rolling model used in the compiled kernels."""
        return self._code

    def to_dict(self) -> dict:
        """Plain dictionary (for checkpoints and reports)."""
        return {
            "restitution": self.restitution,
            "static_friction": self.static_friction,
            "rolling_friction": self.rolling_friction,
            "rolling_model": self.rolling_model,
            "rolling_damping": self.rolling_damping,
        }

    @classmethod
    def from_dict(cls, d: dict) -> Interaction:
        """Inverse of :meth:`to_dict` (a ``damping`` key of older checkpoints is ignored)."""
        return cls(
            float(d["restitution"]),
            float(d["static_friction"]),
            float(d["rolling_friction"]),
            str(d["rolling_model"]),
            float(d.get("rolling_damping", 0.0)),
        )


# ----------------------------------------------------------------------------- effective properties
def effective_youngs_modulus(
    e_i: float, nu_i: float, e_j: float | None = None, nu_j: float | None = None
) -> float:
    """E* [Pa] with 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j (j omitted: j = i)."""
    if e_j is None:
        e_j, nu_j = e_i, nu_i
    return 1.0 / ((1.0 - nu_i**2) / e_i + (1.0 - nu_j**2) / e_j)


def effective_shear_modulus(
    e_i: float, nu_i: float, e_j: float | None = None, nu_j: float | None = None
) -> float:
    """G* [Pa] with EDEM's 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j (= LIGGGHTS Geff)."""
    if e_j is None:
        e_j, nu_j = e_i, nu_i
    return 1.0 / (2.0 * (2.0 - nu_i) * (1.0 + nu_i) / e_i + 2.0 * (2.0 - nu_j) * (1.0 + nu_j) / e_j)


def effective_radius(r_i: float, r_j: float | None = None) -> float:
    """R* [m] with 1/R* = 1/R_i + 1/R_j; ``r_j=None`` (a wall) gives R* = R_i."""
    if r_j is None or math.isinf(r_j):
        return float(r_i)
    return r_i * r_j / (r_i + r_j)


def effective_mass(m_i: float, m_j: float | None = None) -> float:
    """m* [kg] with 1/m* = 1/m_i + 1/m_j; ``m_j=None`` (a wall) gives m* = m_i."""
    if m_j is None or math.isinf(m_j):
        return float(m_i)
    return m_i * m_j / (m_i + m_j)


def damping_ratio(restitution: float) -> float:
    """beta = ln e / sqrt(ln^2 e + pi^2) [1]; 0 for e = 1 (no damping)."""
    e = float(restitution)
    if not (0.0 < e <= 1.0):
        raise InputError(field="restitution", value=restitution, allowed="must be in (0, 1]")
    le = math.log(e)
    return le / math.sqrt(le * le + math.pi**2)


@functools.lru_cache(maxsize=256)
def hertz_restitution(beta: float) -> float:
    """Rebound restitution of a head-on Hertz impact with the EDEM/LIGGGHTS damping of ratio ``beta``.

    Integrates m x'' = -4/3 E* sqrt(R*) x^1.5 - 2 sqrt(5/6) |beta| sqrt(2 E* sqrt(R* x) m) x'
    (velocity-independent, so in units with m = E* sqrt(R*) = v0 = 1) with the force
    unclipped, as the engine has it, until the overlap x returns to zero, and returns the
    rebound / impact speed ratio [1]. An independent check of the kernels: it equals
    exp(beta pi / sqrt(1 - beta^2)), the input e, to the integration tolerance.
    """
    from scipy.integrate import solve_ivp

    b = abs(float(beta))
    if b == 0.0:
        return 1.0
    c = 2.0 * _SQRT_5_6 * b * math.sqrt(2.0)

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        x, v = y
        xp = x if x > 0.0 else 0.0
        return [v, -((4.0 / 3.0) * xp**1.5 + c * xp**0.25 * v)]

    def separated(_t: float, y: np.ndarray) -> float:
        return y[0]

    separated.terminal = True  # type: ignore[attr-defined]
    separated.direction = -1  # type: ignore[attr-defined]
    sol = solve_ivp(
        rhs, (0.0, 50.0), [1e-12, 1.0], events=separated, rtol=1e-10, atol=1e-14, first_step=1e-6,
        max_step=0.01,
    )
    return float(-sol.y_events[0][0][1])


def rayleigh_time(radius: float, density: float, shear_modulus: float, poisson_ratio: float) -> float:
    """Rayleigh time T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) [s] (EDEM help).

    ``radius`` [m] is the smallest particle radius, ``density`` [kg/m^3], ``shear_modulus`` [Pa].
    """
    return math.pi * radius * math.sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766)


def hertz_contact_time(m_star: float, r_star: float, e_star: float, impact_speed: float) -> float:
    """Hertz collision duration T_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5) [s] of an elastic impact.

    ``m_star`` [kg], ``r_star`` [m], ``e_star`` [Pa], ``impact_speed`` v [m/s] (normal approach speed).
    """
    if impact_speed <= 0.0:
        raise InputError(field="impact_speed", value=impact_speed, allowed="must be > 0 m/s")
    return 2.87 * (m_star**2 / (r_star * e_star**2 * impact_speed)) ** 0.2


# ----------------------------------------------------------------------------- compiled kernels
@njit(inline="always", cache=True)
def rolling_torque_constant(wx, wy, wz, torque_magnitude, inertia, dt):
    """Constant-magnitude rolling torque opposing the spin ``w`` [rad/s] (EDEM Standard / CDT).

    ``torque_magnitude`` [N m] is mu_r F_n R (the model's force and lever arm);
    ``inertia`` [kg m^2] is the moment of inertia that the torque decelerates: the
    torque is capped at ``inertia |w| / dt`` so it brings the spin to rest but
    never reverses it within one step (the sign-flip guard). Returns (tx, ty, tz).
    """
    wmag = math.sqrt(wx * wx + wy * wy + wz * wz)
    if wmag <= 0.0:
        return 0.0, 0.0, 0.0
    cap = inertia * wmag / dt
    t = torque_magnitude if torque_magnitude < cap else cap
    s = -t / wmag
    return s * wx, s * wy, s * wz


@njit(inline="always", cache=True)
def rolling_torque_cdt(wx, wy, wz, nx, ny, nz, torque_magnitude, inertia_num, inertia_den, dt):
    """CDT rolling torque on i [N m], LIGGGHTS 3.8 ``rolling_friction cdt`` exactly.

    LIGGGHTS points the torque -mu_r (k_n d) R* along the whole relative spin
    ``w`` [rad/s] and then removes the torque's normal (torsion) part, so the torque is
    -mu_r (k_n d) R* w_t / |w| with w_t the rolling (tangential) part of ``w``: a
    contact that also twists resists rolling less. ``n`` is the unit contact normal,
    ``torque_magnitude`` mu_r (k_n d) R*. The sign-flip guard of
    :func:`rolling_torque_constant` caps |torque| at I |w_t| / dt, i.e. the factor on w_t
    at I / dt, with the inertia I = ``inertia_num / inertia_den`` [kg m^2] (a pair's
    reduced inertia I_i I_j / (I_i + I_j) is passed as its two parts). Branch-free, so the
    pair kernel's contact loop vectorises. Returns (tx, ty, tz); the partner receives the
    opposite.
    """
    wn = wx * nx + wy * ny + wz * nz
    wmag = math.sqrt(wx * wx + wy * wy + wz * wz)
    # |torque| = magnitude |w_t| / |w|, capped at I |w_t| / dt; branch-free (w = 0 gives 0)
    s = -min(torque_magnitude / max(wmag, 1e-300), inertia_num / (inertia_den * dt))
    return s * (wx - wn * nx), s * (wy - wn * ny), s * (wz - wn * nz)


@njit(inline="always", cache=True)
def rolling_torque_epsd(hist, nx, ny, nz, wrx, wry, wrz, k_n, fn_elastic, r_star, mu_r, eta_r, inertia_r, dt):
    """Elastic-plastic spring-dashpot rolling torque on i (LIGGGHTS ``epsd``) [N m].

    ``hist`` (3,) is the stored spring torque [N m], updated in place (rotated into
    the tangent plane, incremented by ``-k_r w_r dt``, capped at mu_r (k_n d) R*).
    ``w_r`` is the relative rolling angular velocity with the torsional part removed,
    ``inertia_r`` [kg m^2] the rolling inertia I_r. Returns (tx, ty, tz) on i
    (j receives the opposite).
    """
    k_r = 2.25 * k_n * mu_r * mu_r * r_star * r_star
    hx = hist[0]
    hy = hist[1]
    hz = hist[2]
    hn = hx * nx + hy * ny + hz * nz
    if hn != 0.0:
        old2 = hx * hx + hy * hy + hz * hz
        hx -= hn * nx
        hy -= hn * ny
        hz -= hn * nz
        new2 = hx * hx + hy * hy + hz * hz
        if new2 > 0.0:
            s = math.sqrt(old2 / new2)
            hx *= s
            hy *= s
            hz *= s
    hx -= k_r * wrx * dt
    hy -= k_r * wry * dt
    hz -= k_r * wrz * dt
    t_max = mu_r * fn_elastic * r_star
    hmag = math.sqrt(hx * hx + hy * hy + hz * hz)
    tx = hx
    ty = hy
    tz = hz
    if hmag > t_max:
        # fully mobilised: plastic, no damping
        s = t_max / hmag
        hx *= s
        hy *= s
        hz *= s
        tx = hx
        ty = hy
        tz = hz
    elif eta_r > 0.0:
        c = eta_r * 2.0 * math.sqrt(inertia_r * k_r)
        tx -= c * wrx
        ty -= c * wry
        tz -= c * wrz
    hist[0] = hx
    hist[1] = hy
    hist[2] = hz
    return tx, ty, tz



@njit(inline="always", cache=True)
def rolling_torque(roll, n, w_i, w_j, lever, inertia, r_star, fn, fe, kn, hist, at, dt):
    """Rolling sub-model dispatch: the torques on i and on j [N m] of the contact's rolling model.

    The one place where the rolling model is chosen, for the pair, plane and mesh paths
    (as LAMMPS' ``pair_style granular`` picks its rolling sub-model): EDEM standard
    (:func:`rolling_torque_constant` on each sphere's own spin, EDEM Theory Reference Guide),
    CDT (:func:`rolling_torque_cdt`) or epsd (:func:`rolling_torque_epsd`), Ai et al.,
    Powder Technol. 206 (2011) 269-282, types A and C.

    ``roll`` = (model code, mu_r, eta_r); ``n`` the unit normal from j to i; ``w_i``, ``w_j``
    the angular velocities [rad/s] (j a wall: the wall's); ``lever`` = (a_i, a_j) [m], the
    contact radii of EDEM standard; ``inertia`` = (I_i, I_j, I_num, I_den, I_r) [kg m^2]: the
    inertias that cap the EDEM torques, the reduced inertia I_num / I_den that caps the CDT
    torque and the epsd rolling inertia; ``r_star`` R* [m]; ``fn``, ``fe`` [N] and ``kn``
    [N/m] from :func:`normal_hertz`; ``hist[at]`` (3,) the epsd spring torque, updated in
    place (indexed here, so no view is made for the other models). Returns
    ``(tix, tiy, tiz, tjx, tjy, tjz)``; a wall's part (j) is not used. Callers apply it only
    where mu_r > 0; the vectorised pair and plane blocks evaluate the CDT branch themselves
    (:func:`rolling_torque_cdt` with mu_r masked to 0 for the other models, branch-free) and
    call this for the other models.
    """
    model, mu_r, eta_r = roll
    nx, ny, nz = n
    wix, wiy, wiz = w_i
    wjx, wjy, wjz = w_j
    if model == ROLL_EDEM_STANDARD:
        # each sphere's own spin and lever arm (EDEM "standard rolling friction")
        tix, tiy, tiz = rolling_torque_constant(wix, wiy, wiz, mu_r * abs(fn) * lever[0], inertia[0], dt)
        tjx, tjy, tjz = rolling_torque_constant(wjx, wjy, wjz, mu_r * abs(fn) * lever[1], inertia[1], dt)
        return tix, tiy, tiz, tjx, tjy, tjz
    wrx = wix - wjx
    wry = wiy - wjy
    wrz = wiz - wjz
    if model == ROLL_CDT:
        rx, ry, rz = rolling_torque_cdt(
            wrx, wry, wrz, nx, ny, nz, mu_r * fe * r_star, inertia[2], inertia[3], dt
        )
        return rx, ry, rz, -rx, -ry, -rz
    wn = wrx * nx + wry * ny + wrz * nz
    rx, ry, rz = rolling_torque_epsd(
        hist[at], nx, ny, nz, wrx - wn * nx, wry - wn * ny, wrz - wn * nz, kn, fe, r_star, mu_r, eta_r,
        inertia[4], dt,
    )
    return rx, ry, rz, -rx, -ry, -rz


def interaction_table(
    materials: list[Material], interactions: dict[tuple[int, int], Interaction]
) -> dict[str, np.ndarray]:
    """Dense per-material-pair coefficient arrays for the kernels.

    Returns arrays of shape (k, k): ``e_star`` [Pa], ``g_star`` [Pa], ``beta``,
    ``mu_s``, ``mu_r``, ``eta_r`` and ``model`` (int64 rolling-model codes), plus
    ``defined`` (bool) saying which pairs have an interaction.
    """
    k = len(materials)
    out = {name: np.zeros((k, k)) for name in ("e_star", "g_star", "beta", "mu_s", "mu_r", "eta_r")}
    out["model"] = np.zeros((k, k), dtype=np.int64)
    out["defined"] = np.zeros((k, k), dtype=np.bool_)
    for a, ma in enumerate(materials):
        for b, mb in enumerate(materials):
            out["e_star"][a, b] = effective_youngs_modulus(
                ma.youngs_modulus, ma.poisson_ratio, mb.youngs_modulus, mb.poisson_ratio
            )
            out["g_star"][a, b] = effective_shear_modulus(
                ma.youngs_modulus, ma.poisson_ratio, mb.youngs_modulus, mb.poisson_ratio
            )
            inter = interactions.get((min(a, b), max(a, b)))
            if inter is None:
                continue
            out["defined"][a, b] = True
            out["beta"][a, b] = inter.beta
            out["mu_s"][a, b] = inter.static_friction
            out["mu_r"][a, b] = inter.rolling_friction
            out["eta_r"][a, b] = inter.rolling_damping
            out["model"][a, b] = inter.rolling_code
    return out


@njit(inline="always", cache=True)
def damping_prefactors(beta, e_star, g_star):
    """Material-pair factors of the Hertz-Mindlin damping coefficients.

    The normal damping coefficient -2 sqrt(5/6) beta sqrt(S_n m*) with
    S_n = 2 E* sqrt(R* d) equals ``c_n`` sqrt(sqrt(R* d) m*), with
    ``c_n`` = -2 sqrt(5/6) beta sqrt(2 E*) [N s m^-1.25 kg^-0.5];
    the tangential one (S_t = 8 G* sqrt(R* d)) is the normal one times
    ``ratio_t`` = sqrt(4 G* / E*) [1]. ``beta`` [1], ``e_star``/``g_star`` [Pa].
    Returns ``(c_n, ratio_t)``; works on scalars and numpy arrays.
    """
    return -2.0 * _SQRT_5_6 * beta * np.sqrt(2.0 * e_star), np.sqrt(4.0 * g_star / e_star)


# The contact law is composed of sub-models in the way LAMMPS' ``pair_style granular`` composes
# its ``hertz/material`` normal, ``mindlin`` tangential and ``sds``/``epsd``-like rolling
# sub-models (LAMMPS documentation, "pair_style granular"): each is a small inlined function
# on scalars, written once and called by the pair, plane and mesh paths of the kernels.
@njit(inline="always", cache=True)
def normal_hertz(nx, ny, nz, vrx, vry, vrz, overlap, e_star, r_star, m_star, c_n):
    """Normal sub-model: Hertz spring with the EDEM / LIGGGHTS viscous damping (EDEM Theory
    Reference Guide, "Hertz-Mindlin (no slip)"), branch-free.

    S_n = 2 E* sqrt(R* d), the elastic force F_e = 2/3 S_n d = 4/3 E* sqrt(R*) d^1.5 and the
    damping gamma_n = ``c_n`` sqrt(sqrt(R* d) m*) (``c_n`` from :func:`damping_prefactors`);
    ``vr`` is the contact-point relative velocity (i minus j) [m/s], ``n`` the unit normal
    from j to i, ``overlap`` d [m]. Returns ``(fn, fe, kn, vn, root, gamma_n)``: the normal
    force F_e - gamma_n v_n [N] (unclipped, as LIGGGHTS 3.8), F_e [N], k_n = 2/3 S_n [N/m],
    the normal relative velocity [m/s], sqrt(R* d) [m] and gamma_n [kg/s], the last two for
    the tangential sub-model.
    """
    root = math.sqrt(r_star * overlap)
    s_n = 2.0 * e_star * root
    fe = (2.0 / 3.0) * s_n * overlap
    gamma_n = c_n * math.sqrt(root * m_star)
    vn = vrx * nx + vry * ny + vrz * nz
    fn = fe - gamma_n * vn
    return fn, fe, (2.0 / 3.0) * s_n, vn, root, gamma_n


@njit(inline="always", cache=True)
def tangential_mindlin(n, vr, vn, root, gamma_n, fn, coef, h, dt):
    """Tangential sub-model: Mindlin (no slip) spring on the stored displacement with a Coulomb
    cap, LIGGGHTS 3.8 ``tangential history`` exactly, branch-free.

    The stored tangential displacement ``h`` = (h_x, h_y, h_z) [m] is incremented by v_t dt and
    projected onto the tangent plane; S_t = 8 G* sqrt(R* d) (``root`` = sqrt(R* d) [m],
    ``gamma_n`` [kg/s], ``vn`` [m/s] and ``fn`` [N] from :func:`normal_hertz`, damping
    gamma_n ratio_t). ``n`` is the unit normal, ``vr`` the contact-point relative velocity
    [m/s], ``coef`` = (G* [Pa], ratio_t, mu_s). When |F_t| exceeds mu_s |F_n| the spring
    force is scaled back to the Coulomb limit (no damping) and ``h`` with it.
    Returns ``(ftx, fty, ftz, hx, hy, hz)``: the tangential force on i [N] and the new
    displacement [m].
    """
    nx, ny, nz = n
    vrx, vry, vrz = vr
    g_star, ratio_t, mu_s = coef
    hx, hy, hz = h
    vtx = vrx - vn * nx
    vty = vry - vn * ny
    vtz = vrz - vn * nz
    hx = hx + vtx * dt
    hy = hy + vty * dt
    hz = hz + vtz * dt
    hn = hx * nx + hy * ny + hz * nz
    hx -= hn * nx
    hy -= hn * ny
    hz -= hn * nz
    s_t = 8.0 * g_star * root
    ftx = -s_t * hx
    fty = -s_t * hy
    ftz = -s_t * hz
    f2 = ftx * ftx + fty * fty + ftz * ftz
    fc = mu_s * abs(fn)
    sliding = f2 > fc * fc
    # sliding: scale the spring force (and the displacement) to the Coulomb limit, no damping
    ratio = fc / math.sqrt(f2) if sliding else 1.0
    gamma_t = 0.0 if sliding else gamma_n * ratio_t
    ftx = ftx * ratio - gamma_t * vtx
    fty = fty * ratio - gamma_t * vty
    ftz = ftz * ratio - gamma_t * vtz
    hx *= ratio
    hy *= ratio
    hz *= ratio
    return ftx, fty, ftz, hx, hy, hz


@njit(inline="always", cache=True)
def hertz_mindlin_law(n, vr, overlap, coef, r_star, m_star, h, dt):
    """Normal plus tangential Hertz-Mindlin force on i, without branches (the kernels' form).

    The composition of :func:`normal_hertz` and :func:`tangential_mindlin`: one root
    sqrt(R* d) gives S_n = 2 E* sqrt(R* d) and S_t = 8 G* sqrt(R* d), one more the damping
    (``c_n``, ``ratio_t`` from :func:`damping_prefactors`). Branch-free, so a loop over
    contacts vectorises. ``n`` = (n_x, n_y, n_z) is the unit normal from j to i, ``vr`` the
    contact-point relative velocity (i minus j) [m/s], ``overlap`` d [m], ``coef`` =
    (E* [Pa], G* [Pa], c_n, ratio_t, mu_s) of the material pair, ``r_star`` R* [m],
    ``m_star`` m* [kg], ``h`` the stored tangential displacement [m], ``dt`` [s].
    Returns ``(fx, fy, fz, ftx, fty, ftz, fn, fe, kn, hx, hy, hz)``: total force on i and its
    tangential part [N], the normal force (unclipped, as LIGGGHTS 3.8), the elastic normal
    force k_n d [N], k_n = S_n 2/3 [N/m], the new tangential displacement [m].
    """
    nx, ny, nz = n
    vrx, vry, vrz = vr
    e_star, g_star, c_n, ratio_t, mu_s = coef
    fn, fe, kn, vn, root, gamma_n = normal_hertz(
        nx, ny, nz, vrx, vry, vrz, overlap, e_star, r_star, m_star, c_n
    )
    ftx, fty, ftz, hx, hy, hz = tangential_mindlin(
        n, vr, vn, root, gamma_n, fn, (g_star, ratio_t, mu_s), h, dt
    )
    return fn * nx + ftx, fn * ny + fty, fn * nz + ftz, ftx, fty, ftz, fn, fe, kn, hx, hy, hz
