"""The compiled neighbour list, pair loop and plane stage against plain-Python references.

* Neighbour list: every pair within r_i + r_j + skin (minimum image on periodic axes),
  each once, rows sorted by partner uid, on both build paths (the single scan into
  per-thread buffers, and the two-pass fill it falls back to when a buffer overflows).
* Pair loop (gathered, vectorised contact blocks): forces, torques and the updated
  tangential and rolling histories of every contact equal the documented laws evaluated
  pair by pair in pure Python (`normal_force`, `tangential_force`, the three rolling
  models), for a two-material system whose three material pairs use the three rolling
  models, with sticking and sliding contacts, on 1 and 2 threads.
* Plane stage (gathered, vectorised too): sphere forces and torques, the load and moment on
  each plane, histories and contact flags, for two planes of two materials.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference_laws as R

from wheelloader.dem import _kernels as K
from wheelloader.dem import contact as C
from wheelloader.dem.state import (
    Domain,
    NeighbourList,
    PairFactors,
    PairTables,
    Planes,
    RunControl,
    Spheres,
    Work,
)

SKIN = 0.001


SPACING = 0.009


def _pair_tables(tab: dict) -> PairTables:
    return PairTables(e_star=tab["e_star"], g_star=tab["g_star"], beta=tab["beta"], mu_s=tab["mu_s"],
                      mu_r=tab["mu_r"], eta_r=tab["eta_r"], model=tab["model"])


def _spheres(n_side: int = 8, seed: int = 3):
    """A jittered lattice of polydisperse spheres with many small overlaps."""
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(*[np.arange(n_side)] * 3, indexing="ij"), -1).reshape(-1, 3)
    pos = 0.006 + g * SPACING + rng.uniform(-0.0008, 0.0008, g.shape)
    rad = rng.uniform(0.0045, 0.0055, len(pos))
    return np.ascontiguousarray(pos), rad, rng


def _build(pos, rad, lo, hi, periodic, T, old=None):
    n = len(pos)
    uid = np.arange(n, dtype=np.int64)
    body = np.arange(n, dtype=np.int64)
    empty = (np.zeros(1, np.int64), np.zeros(0, np.int32), np.zeros(0, np.int64), np.zeros((0, 3)),
             np.zeros((0, 3)), np.zeros(0, np.int64))
    spare = empty
    old = old if old is not None else empty
    z3, z1 = np.zeros((n, 3)), np.zeros(n)
    sph = Spheres(pos=pos, vel=z3, omg=z3, force=z3, torque=z3, ref=z3, rad=rad, mat=uid, uid=uid,
                  body=body, meff=z1, ieff=z1, invm=z1, invI=z1, off=z3)
    ctl = RunControl(nsteps=0, step0=0, dt=0.0, gravity=np.zeros(3), lo=np.asarray(lo, float),
                     hi=np.asarray(hi, float), periodic=np.array(periodic), skin=SKIN, threads=T, rigid=False,
                     use_hr=False, flags=np.zeros(K.N_FLAGS, np.int64), err_out=np.zeros(3, np.int64))
    work = Work(row_of_uid=np.full(n, -1, np.int64), bounds=np.zeros(T + 1, np.int64),
                fbuf=np.zeros((T, n, 3)), tbuf=np.zeros((T, n, 3)))
    out = K.build_neighbour_list(sph, ctl, NeighbourList(*spare), NeighbourList(*old), work)
    return out, uid


def _brute_pairs(pos, rad, lo, hi, periodic):
    length = np.asarray(hi) - np.asarray(lo)
    d = pos[:, None, :] - pos[None, :, :]
    for a in range(3):
        if periodic[a]:
            d[..., a] -= length[a] * np.round(d[..., a] / length[a])
    dist = np.sqrt((d**2).sum(-1))
    upper = np.arange(len(pos))[None, :] > np.arange(len(pos))[:, None]
    i, j = np.nonzero((dist < rad[:, None] + rad[None, :] + SKIN) & upper)
    return set(zip(i.tolist(), j.tolist(), strict=True))


@pytest.mark.parametrize("periodic", [(False, False, False), (True, False, True)])
@pytest.mark.parametrize("threads", [1, 2])
def test_neighbour_list_equals_brute_force_on_both_build_paths(periodic, threads):
    pos, rad, _ = _spheres()
    lo, hi = (0.0, 0.0, 0.0), (SPACING * 8,) * 3
    truth = _brute_pairs(pos, rad, lo, hi, periodic)
    assert len(truth) > 1200
    first, uid = _build(pos, rad, lo, hi, periodic, threads)  # no previous list: buffers overflow
    second, _ = _build(pos, rad, lo, hi, periodic, threads, old=first)  # sized from the first: one scan
    for off, nb_j, nb_uid, *_ in (first, second):
        total = off[-1]
        got = {(i, int(j)) for i in range(len(pos)) for j in nb_j[off[i]:off[i + 1]]}
        assert total == len(truth) and got == truth
        assert np.array_equal(nb_uid[:total], uid[nb_j[:total]])
        for i in range(len(pos)):
            assert np.all(np.diff(nb_uid[off[i]:off[i + 1]]) > 0)


def _materials():
    a = C.Material("a", density=2500.0, poisson_ratio=0.3, youngs_modulus=5e6)
    b = C.Material("b", density=3000.0, poisson_ratio=0.25, shear_modulus=3e6)
    inter = {
        (0, 0): C.Interaction(0.5, 0.5, rolling_friction=0.1, rolling_model="cdt"),
        (0, 1): C.Interaction(0.3, 0.3, rolling_friction=0.2, rolling_model="edem_standard"),
        (1, 1): C.Interaction(0.7, 0.8, rolling_friction=0.15, rolling_model="epsd", rolling_damping=0.3),
    }
    return [a, b], inter


def _reference(pos, vel, omg, rad, mat, meff, ieff, off, nb_j, ht, hr, tab, dt):
    """Forces, torques and histories pair by pair, in pure Python, from the documented laws."""
    n = len(pos)
    force = np.zeros((n, 3))
    torque = np.zeros((n, 3))
    ht = ht.copy()
    hr = hr.copy()
    normal_force = R.normal_force.py_func
    tangential_force = R.tangential_force.py_func
    epsd = C.rolling_torque_epsd.py_func
    contacts = sliding = 0
    for i in range(n):
        for k in range(off[i], off[i + 1]):
            j = nb_j[k]
            d = pos[i] - pos[j]
            dist = math.sqrt(d @ d)
            overlap = rad[i] + rad[j] - dist
            if overlap <= 0.0:
                ht[k] = 0.0
                continue
            contacts += 1
            nrm = d / dist
            a_i = rad[i] - overlap / 2
            a_j = rad[j] - overlap / 2
            r_star = rad[i] * rad[j] / (rad[i] + rad[j])
            m_star = meff[i] * meff[j] / (meff[i] + meff[j])
            mi, mj = mat[i], mat[j]
            vr = vel[i] - vel[j] - np.cross(a_i * omg[i] + a_j * omg[j], nrm)
            vn = vr @ nrm
            vt = vr - vn * nrm
            fn, fe, kn = normal_force(overlap, vn, tab["e_star"][mi, mj], r_star, m_star, tab["beta"][mi, mj])
            h = ht[k].copy()
            ft = np.array(tangential_force(h, *nrm, *vt, overlap, fn, tab["g_star"][mi, mj], r_star, m_star,
                                           tab["beta"][mi, mj], tab["mu_s"][mi, mj], dt))
            sliding += abs(math.sqrt(ft @ ft) - tab["mu_s"][mi, mj] * abs(fn)) < 1e-12 * abs(fn)
            ht[k] = h
            f = fn * nrm + ft
            ti = -a_i * np.cross(nrm, ft)
            tj = -a_j * np.cross(nrm, ft)
            mu_r = tab["mu_r"][mi, mj]
            model = tab["model"][mi, mj]
            if model == C.ROLL_CDT:
                w = omg[i] - omg[j]
                wt = w - (w @ nrm) * nrm
                wmag = math.sqrt(w @ w)
                inertia = ieff[i] * ieff[j] / (ieff[i] + ieff[j])
                if wmag > 0:
                    scale = min(mu_r * fe * r_star / wmag, inertia / dt)
                    ti -= scale * wt
                    tj += scale * wt
            elif model == C.ROLL_EDEM_STANDARD:
                for w, a, inertia, t in ((omg[i], a_i, ieff[i], ti), (omg[j], a_j, ieff[j], tj)):
                    wmag = math.sqrt(w @ w)
                    if wmag > 0:
                        t -= min(mu_r * abs(fn) * a, inertia * wmag / dt) * w / wmag
            else:
                w = omg[i] - omg[j]
                wt = w - (w @ nrm) * nrm
                ii = meff[i] * rad[i] ** 2
                jj = meff[j] * rad[j] ** 2
                hrk = hr[k].copy()
                r = np.array(epsd(hrk, *nrm, *wt, kn, fe, r_star, mu_r, tab["eta_r"][mi, mj],
                                  1.4 * ii * jj / (ii + jj), dt))
                hr[k] = hrk
                ti += r
                tj -= r
            force[i] += f
            force[j] -= f
            torque[i] += ti
            torque[j] += tj
    return force, torque, ht, hr, contacts, sliding


@pytest.mark.parametrize("threads", [1, 2])
def test_pair_loop_equals_the_laws_pair_by_pair(threads):
    pos, rad, rng = _spheres()
    n = len(pos)
    lo, hi = (0.0, 0.0, 0.0), (0.08, 0.08, 0.08)
    (off, nb_j, nb_uid, _, _, _), _ = _build(pos, rad, lo, hi, (False, False, False), threads)
    materials, inter = _materials()
    mat = rng.integers(0, 2, n).astype(np.int64)
    dens = np.array([m.density for m in materials])[mat]
    meff = dens * 4 / 3 * math.pi * rad**3
    ieff = 0.4 * meff * rad**2
    vel = rng.normal(0, 0.05, (n, 3))
    omg = rng.normal(0, 20.0, (n, 3))
    total = off[-1]
    # stored displacements up to ~0.2 mm: some contacts stick, others slide
    ht = rng.normal(0, 1e-4, (total, 3))
    hr = rng.normal(0, 1e-7, (total, 3))
    tab = C.interaction_table(materials, inter)
    dt = 1e-5
    f_ref, t_ref, ht_ref, hr_ref, contacts, sliding = _reference(
        pos, vel, omg, rad, mat, meff, ieff, off, nb_j, ht, hr, tab, dt
    )
    assert contacts > 800 and 0.1 * contacts < sliding < 0.9 * contacts
    assert len(set(zip(mat[np.repeat(np.arange(n), np.diff(off))], mat[nb_j[:total]], strict=True))) >= 3
    fbuf = np.zeros((threads, n, 3))
    tbuf = np.zeros((threads, n, 3))
    bounds = np.array([(n * t) // threads for t in range(threads + 1)])
    ht_k, hr_k = ht.copy(), hr.copy()
    z3 = np.zeros((n, 3))
    sph = Spheres(pos=pos, vel=vel, omg=omg, force=z3, torque=z3, ref=z3, rad=rad, mat=mat, uid=np.arange(n),
                  body=np.arange(n), meff=meff, ieff=ieff, invm=1 / meff, invI=1 / ieff, off=z3)
    nl = NeighbourList(off=off, j=nb_j, uid=np.zeros(nb_j.size, np.int64), ht=ht_k, hr=hr_k,
                       row=np.zeros(nb_j.size, np.int64))
    dom = Domain(lo=np.zeros(3), hi=np.ones(3), periodic=np.zeros(3, bool), length=np.ones(3),
                 inv_length=np.ones(3))
    K.pair_forces(
        sph, nl, dom, _pair_tables(tab),
        K.pair_tables(tab["e_star"], tab["g_star"], tab["beta"], tab["mu_r"], tab["model"]),
        dt, Work(row_of_uid=np.zeros(0, np.int64), bounds=bounds, fbuf=fbuf, tbuf=tbuf), threads,
        K.pair_scratch(threads),
    )
    f_scale = np.abs(f_ref).max()
    t_scale = np.abs(t_ref).max()
    np.testing.assert_allclose(fbuf.sum(0), f_ref, rtol=0, atol=1e-12 * f_scale)
    np.testing.assert_allclose(tbuf.sum(0), t_ref, rtol=0, atol=1e-12 * t_scale)
    np.testing.assert_allclose(ht_k[:total], ht_ref[:total], rtol=0, atol=1e-12 * np.abs(ht_ref).max())
    np.testing.assert_allclose(hr_k[:total], hr_ref[:total], rtol=0, atol=1e-12 * np.abs(hr_ref).max())


def _plane_reference(pos, vel, omg, rad, mat, meff, ieff, planes, p_ht, p_hr, p_flag, tab, dt):
    """Plane contacts sphere by sphere in pure Python: forces, torques, wall loads, histories."""
    normal_force = R.normal_force.py_func
    tangential_force = R.tangential_force.py_func
    epsd = C.rolling_torque_epsd.py_func
    n = len(pos)
    force = np.zeros((n, 3))
    torque = np.zeros((n, 3))
    wall = np.zeros((len(planes), 6))
    p_ht = p_ht.copy()
    p_hr = p_hr.copy()
    models = set()
    for i in range(n):
        for p, (point, nrm, mw, ref) in enumerate(planes):
            h = (pos[i] - point) @ nrm
            overlap = rad[i] - h
            if overlap <= 0.0:
                if p_flag[i] & (1 << p):
                    p_ht[p, i] = 0.0
                    p_hr[p, i] = 0.0
                continue
            mi = mat[i]
            a = rad[i] - overlap / 2
            vr = vel[i] - np.cross(a * omg[i], nrm)
            vn = vr @ nrm
            fn, fe, kn = normal_force(
                overlap, vn, tab["e_star"][mi, mw], rad[i], meff[i], tab["beta"][mi, mw]
            )
            hist = p_ht[p, i].copy()
            ft = np.array(tangential_force(hist, *nrm, *(vr - vn * nrm), overlap, fn, tab["g_star"][mi, mw],
                                           rad[i], meff[i], tab["beta"][mi, mw], tab["mu_s"][mi, mw], dt))
            p_ht[p, i] = hist
            f = fn * nrm + ft
            t = -a * np.cross(nrm, ft)
            mu_r, model = tab["mu_r"][mi, mw], tab["model"][mi, mw]
            models.add(int(model))
            w = omg[i]
            wmag = math.sqrt(w @ w)
            wt = w - (w @ nrm) * nrm
            if model == C.ROLL_CDT:
                t -= min(mu_r * fe * rad[i] / wmag, ieff[i] / dt) * wt
            elif model == C.ROLL_EDEM_STANDARD:
                t -= min(mu_r * abs(fn) * a, ieff[i] * wmag / dt) * w / wmag
            else:
                hr = p_hr[p, i].copy()
                t += np.array(epsd(hr, *nrm, *wt, kn, fe, rad[i], mu_r, tab["eta_r"][mi, mw],
                                   1.4 * meff[i] * rad[i] ** 2, dt))
                p_hr[p, i] = hr
            force[i] += f
            torque[i] += t
            # the plane takes minus the sphere's force and minus its moment about the reference
            # point, (c - ref) x f + t: the rolling couple included (angular momentum balance)
            wall[p, :3] -= f
            wall[p, 3:] -= np.cross(pos[i] - ref, f) + t
    return force, torque, wall, p_ht, p_hr, models


@pytest.mark.parametrize("threads", [1, 2])
def test_plane_stage_equals_the_laws_contact_by_contact(threads):
    """Spheres against a floor and a side wall of two materials: all three rolling models."""
    rng = np.random.default_rng(5)
    n = 400
    rad = rng.uniform(0.0045, 0.0055, n)
    pos = rng.uniform(0.0, 0.1, (n, 3))
    # half the spheres within reach of the floor (z = 0) or the side wall (x = 0.1)
    pos[: n // 4, 2] = rad[: n // 4] + rng.uniform(-0.001, 0.0012, n // 4)
    pos[n // 4 : n // 2, 0] = 0.1 - rad[n // 4 : n // 2] + rng.uniform(-0.0012, 0.001, n // 4)
    pos = np.ascontiguousarray(pos)
    a, b = _materials()[0]
    steel = C.Material("steel", density=7850.0, poisson_ratio=0.3, youngs_modulus=2e11)
    rubber = C.Material("rubber", density=1100.0, poisson_ratio=0.45, youngs_modulus=1e7)
    inter = {
        (0, 2): C.Interaction(0.5, 0.5, rolling_friction=0.1, rolling_model="cdt"),
        (1, 2): C.Interaction(0.6, 0.7, rolling_friction=0.2, rolling_model="epsd", rolling_damping=0.4),
        (0, 3): C.Interaction(0.4, 0.3, rolling_friction=0.15, rolling_model="edem_standard"),
        (1, 3): C.Interaction(0.8, 0.9, rolling_friction=0.05, rolling_model="cdt"),
    }
    tab = C.interaction_table([a, b, steel, rubber], inter)
    mat = rng.integers(0, 2, n).astype(np.int64)
    meff = np.array([a.density, b.density])[mat] * 4 / 3 * math.pi * rad**3
    ieff = 0.4 * meff * rad**2
    vel = rng.normal(0, 0.05, (n, 3))
    omg = rng.normal(0, 20.0, (n, 3))
    planes = [
        (np.zeros(3), np.array([0.0, 0.0, 1.0]), 2, np.array([0.05, 0.05, 0.0])),
        (np.array([0.1, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0]), 3, np.array([0.1, 0.0, 0.02])),
    ]
    P = len(planes)
    p_point = np.ascontiguousarray([pl[0] for pl in planes])
    p_normal = np.ascontiguousarray([pl[1] for pl in planes])
    p_mat = np.array([pl[2] for pl in planes], dtype=np.int64)
    p_ref = np.ascontiguousarray([pl[3] for pl in planes])
    p_ht = rng.normal(0, 1e-4, (P, n, 3))
    p_hr = rng.normal(0, 1e-7, (P, n, 3))
    p_near = np.zeros(n, dtype=np.int64)
    K.plane_near_flags(pos, rad, p_point, p_normal, 0.002, p_near, threads)
    p_flag = p_near & rng.integers(0, 4, n)  # some contacts "touching at the last step"
    dt = 1e-5
    f_ref, t_ref, w_ref, ht_ref, hr_ref, models = _plane_reference(
        pos, vel, omg, rad, mat, meff, ieff, planes, p_ht, p_hr, p_flag, tab, dt
    )
    assert models == {C.ROLL_CDT, C.ROLL_EDEM_STANDARD, C.ROLL_EPSD}
    s_force = np.zeros((n, 3))
    s_torque = np.zeros((n, 3))
    wall_part = np.zeros((threads, P, 6))
    ht_k, hr_k, flag_k = p_ht.copy(), p_hr.copy(), p_flag.copy()
    c_n, ratio_t, mu_cdt, other, any_other = K.pair_tables(
        tab["e_star"], tab["g_star"], tab["beta"], tab["mu_r"], tab["model"]
    )
    z3 = np.zeros((n, 3))
    sph = Spheres(pos=pos, vel=vel, omg=omg, force=s_force, torque=s_torque, ref=z3, rad=rad, mat=mat,
                  uid=np.arange(n), body=np.arange(n), meff=meff, ieff=ieff, invm=1 / meff, invI=1 / ieff,
                  off=z3)
    work = Work(row_of_uid=np.zeros(0, np.int64), bounds=np.zeros(threads + 1, np.int64),
                fbuf=np.zeros((threads, n, 3)), tbuf=np.zeros((threads, n, 3)))
    planes_k = Planes(point=p_point, normal=p_normal, mat=p_mat, ref=p_ref, ht=ht_k, hr=hr_k, flag=flag_k)
    K.finish_forces(
        sph, work, planes_k, p_near, True, _pair_tables(tab),
        PairFactors(c_n, ratio_t, mu_cdt, other, any_other), dt, wall_part, threads, False, np.zeros(3),
        np.full((threads, 2), -1, np.int64), K.pair_scratch(threads),
    )
    np.testing.assert_allclose(s_force, f_ref, rtol=0, atol=1e-12 * np.abs(f_ref).max())
    np.testing.assert_allclose(s_torque, t_ref, rtol=0, atol=1e-12 * np.abs(t_ref).max())
    np.testing.assert_allclose(wall_part.sum(0), w_ref, rtol=0, atol=1e-12 * np.abs(w_ref).max())
    np.testing.assert_allclose(ht_k, ht_ref, rtol=0, atol=1e-12 * np.abs(ht_ref).max())
    np.testing.assert_allclose(hr_k, hr_ref, rtol=0, atol=1e-12 * np.abs(hr_ref).max())
    touching = np.array([[rad[i] - (pos[i] - pl[0]) @ pl[1] > 0 for pl in planes] for i in range(n)])
    assert touching.sum() > 60
    assert np.array_equal(flag_k, (touching * (1 << np.arange(P))).sum(1))
