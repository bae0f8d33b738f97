"""Insertion regions, random loose packing and random orientations.

Independent truths: analytic containment of boxes, cylinders, convex polyhedra and a torus;
all-pairs overlap checks with scipy's cKDTree; the RSA saturation density of equal spheres in
3-D, 0.3828 (Torquato, Uche & Stillinger, Phys. Rev. E 74 (2006) 061308); the Haar measure on
SO(3) (mean rotation matrix 0, rotation angle CDF (t - sin t) / pi).
"""

from __future__ import annotations

import math

import meshio
import numpy as np
import pytest
import trimesh
from scipy import stats
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from wheelloader.dem.distributions import Constant, Uniform
from wheelloader.dem.insertion import (
    BoxRegion,
    CylinderRegion,
    MeshRegion,
    count_for_volume,
    random_loose_packing,
    random_quaternions,
)
from wheelloader.errors import InputError

RSA_SATURATION_3D = 0.38278  # Torquato, Uche & Stillinger (2006), Table I, d = 3


def _assert_no_overlaps(pos: np.ndarray, radii: np.ndarray) -> None:
    tree = cKDTree(pos)
    pairs = np.array(sorted(tree.query_pairs(2.0 * radii.max())), dtype=np.int64).reshape(-1, 2)
    if pairs.size:
        d = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1)
        assert np.all(d >= radii[pairs[:, 0]] + radii[pairs[:, 1]] - 1e-12)


def _halfspaces(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """Outward unit normals n and offsets c of a convex mesh's faces: inside iff n.p <= c."""
    n = mesh.face_normals
    c = np.einsum("ij,ij->i", n, mesh.triangles[:, 0, :])
    return n, c


def _rotated_box_mesh() -> trimesh.Trimesh:
    box = trimesh.creation.box((0.12, 0.08, 0.10))
    box.apply_transform(trimesh.transformations.rotation_matrix(0.5, [1, 2, 3]))
    box.apply_translation((0.3, -0.2, 0.1))
    return box


# ----------------------------------------------------------------------------------------- regions


def test_box_region_geometry_and_inset():
    reg = BoxRegion((0, 0, 0), (1.0, 2.0, 3.0))
    assert reg.volume == pytest.approx(6.0)
    lo, hi = reg.bounds
    assert lo.tolist() == [0, 0, 0] and hi.tolist() == [1, 2, 3]
    p = np.array([[0.5, 1.0, 1.5], [0.05, 1.0, 1.5], [1.2, 1.0, 1.0]])
    assert reg.contains(p).tolist() == [True, True, False]
    assert reg.inset_contains(p, 0.1).tolist() == [True, False, False]
    assert reg.inset_contains(p, np.array([0.4, 0.04, 0.0])).tolist() == [True, True, False]


def test_cylinder_region_matches_analytic_membership():
    reg = CylinderRegion((0.1, -0.2, 0.5), 0.3, 0.4)
    assert reg.volume == pytest.approx(math.pi * 0.09 * 0.4)
    p = np.random.default_rng(0).uniform((-0.3, -0.6, 0.4), (0.5, 0.2, 1.0), size=(20000, 3))
    rho = np.hypot(p[:, 0] - 0.1, p[:, 1] + 0.2)
    margin = 0.02
    expected = (rho <= 0.3 - margin) & (p[:, 2] >= 0.5 + margin) & (p[:, 2] <= 0.9 - margin)
    assert np.array_equal(reg.inset_contains(p, margin), expected)


def test_mesh_region_convex_polyhedron_inset_matches_plane_distances():
    mesh = _rotated_box_mesh()
    reg = MeshRegion(mesh.vertices, mesh.faces)
    assert reg.volume == pytest.approx(0.12 * 0.08 * 0.10, rel=1e-12)
    n, c = _halfspaces(mesh)
    lo, hi = reg.bounds
    p = np.random.default_rng(1).uniform(lo, hi, size=(5000, 3))
    clearance = np.min(c[None, :] - p @ n.T, axis=1)  # exact for interior points of a convex body
    margin = 0.01
    expected = clearance >= margin
    keep = np.abs(clearance - margin) > 1e-9  # leave out points on the boundary itself
    assert np.array_equal(reg.inset_contains(p, margin)[keep], expected[keep])
    off_surface = np.abs(clearance) > 1e-9
    assert np.array_equal(reg.contains(p)[off_surface], (clearance >= 0)[off_surface])


def test_mesh_region_torus_containment_non_convex():
    R, r = 0.1, 0.03
    mesh = trimesh.creation.torus(R, r, major_sections=64, minor_sections=32)
    reg = MeshRegion(mesh.vertices, mesh.faces[:, ::-1])  # inward winding is flipped internally
    p = np.random.default_rng(2).uniform((-0.14, -0.14, -0.04), (0.14, 0.14, 0.04), size=(6000, 3))
    dist = np.hypot(np.hypot(p[:, 0], p[:, 1]) - R, p[:, 2])  # distance from the tube's core circle
    clear = np.abs(dist - r) > 0.002  # the faceted surface lies within 0.5 mm of the true torus
    assert np.array_equal(reg.contains(p)[clear], (dist < r)[clear])
    assert reg.volume == pytest.approx(2 * math.pi**2 * R * r**2, rel=0.01)


# ----------------------------------------------------------------------------------------- packing


@pytest.mark.parametrize("kind", ["box", "cylinder", "mesh"])
def test_packing_has_no_overlaps_and_stays_inside(kind):
    rng = np.random.default_rng(3)
    radii = Uniform(0.003, 0.006).sample(3000, rng)
    if kind == "box":
        reg = BoxRegion((-0.1, -0.1, 0.0), (0.1, 0.1, 0.2))
    elif kind == "cylinder":
        reg = CylinderRegion((0.0, 0.0, 0.1), 0.1, 0.25)
    else:
        sphere = trimesh.creation.icosphere(2, 0.12)
        reg = MeshRegion(sphere.vertices, sphere.faces)
    pos, idx = random_loose_packing(reg, radii, rng)
    assert idx.size > 1500 and np.all(np.diff(idx) > 0)
    r = radii[idx]
    _assert_no_overlaps(pos, r)
    if kind == "box":
        assert np.all(pos - r[:, None] >= (-0.1, -0.1, 0.0)) and np.all(pos + r[:, None] <= (0.1, 0.1, 0.2))
    elif kind == "cylinder":
        assert np.all(np.hypot(pos[:, 0], pos[:, 1]) + r <= 0.1)
        assert np.all(pos[:, 2] - r >= 0.1) and np.all(pos[:, 2] + r <= 0.35)
    else:
        n, c = _halfspaces(trimesh.creation.icosphere(2, 0.12))
        assert np.all(np.min(c[None, :] - pos @ n.T, axis=1) >= r - 1e-12)


def _central_solid_fraction(pos: np.ndarray, r: float) -> float:
    # central cube 4 diameters from the walls of the 0.1 m box (wall layering excluded)
    inner = np.all((pos > 0.02) & (pos < 0.08), axis=1)
    return inner.sum() * (4.0 / 3.0) * math.pi * r**3 / 0.06**3


def test_rsa_solid_fraction_of_equal_spheres_approaches_saturation_from_below():
    r = 0.0025
    reg = BoxRegion((0, 0, 0), (0.1, 0.1, 0.1))
    pos, idx = random_loose_packing(reg, np.full(20000, r), 4)  # defaults: the practical fill
    _assert_no_overlaps(pos, np.full(idx.size, r))
    assert idx.size < 20000  # region full: the caller gets fewer than requested
    assert 0.33 < _central_solid_fraction(pos, r) < RSA_SATURATION_3D
    # every sphere gets its 1000 trials: more spheres fit, closer to the RSA limit, never beyond
    pos_full, idx_full = random_loose_packing(reg, np.full(8000, r), 4, failures_to_give_up=0)
    _assert_no_overlaps(pos_full, np.full(idx_full.size, r))
    assert idx_full.size > idx.size
    assert 0.35 < _central_solid_fraction(pos_full, r) < RSA_SATURATION_3D


def test_packing_places_everything_when_there_is_room_and_is_reproducible():
    reg = CylinderRegion((0, 0, 0), 0.2, 0.3)
    radii = np.full(500, 0.004)
    pos, idx = random_loose_packing(reg, radii, 11)
    assert idx.tolist() == list(range(500))
    pos2, _ = random_loose_packing(reg, radii, np.random.default_rng(11))
    assert np.array_equal(pos, pos2)
    pos3, _ = random_loose_packing(reg, radii, 12)
    assert not np.array_equal(pos, pos3)


def test_packing_avoids_existing_spheres():
    rng = np.random.default_rng(5)
    reg = BoxRegion((0, 0, 0), (0.1, 0.1, 0.1))
    existing = rng.uniform(-0.01, 0.11, size=(400, 3))  # some centres outside the region
    ex_r = np.full(400, 0.006)
    pos, idx = random_loose_packing(reg, np.full(2000, 0.003), rng, existing_positions=existing,
                                    existing_radii=ex_r)
    d, _ = cKDTree(existing).query(pos)
    assert idx.size > 500 and np.all(d >= 0.009 - 1e-12)


def test_clearance_keeps_a_gap():
    reg = BoxRegion((0, 0, 0), (0.05, 0.05, 0.05))
    pos, idx = random_loose_packing(reg, np.full(300, 0.002), 6, clearance=0.0005)
    _assert_no_overlaps(pos, np.full(idx.size, 0.00225))
    assert pos.min() >= 0.0025 - 1e-12 and pos.max() <= 0.05 - 0.0025 + 1e-12


@pytest.mark.parametrize(
    "call",
    [
        lambda: random_loose_packing(BoxRegion((0, 0, 0), (1, 1, 1)), [0.1, -0.1], 0),
        lambda: random_loose_packing(BoxRegion((0, 0, 0), (1, 1, 1)), [0.1, float("nan")], 0),
        lambda: random_loose_packing(BoxRegion((0, 0, 0), (1, 1, 1)), [0.1], 0, max_attempts_per_particle=0),
        lambda: random_loose_packing("box", [0.1], 0),
        lambda: random_loose_packing(BoxRegion((0, 0, 0), (1, 1, 1)), [0.1], 0,
                                     existing_positions=[[0.5, 0.5, 0.5]]),
        lambda: BoxRegion((0, 0, 0), (1, -1, 1)),
        lambda: BoxRegion((0, 0), (1, 1)),
        lambda: CylinderRegion((0, 0, 0), 0.0, 1.0),
        lambda: CylinderRegion((0, 0, float("nan")), 1.0, 1.0),
        lambda: MeshRegion(trimesh.creation.box().vertices, trimesh.creation.box().faces[:-1]),
        lambda: MeshRegion(trimesh.creation.box().vertices, trimesh.creation.box().faces + 10),
        lambda: BoxRegion((0, 0, 0), (1, 1, 1)).inset_contains([[0.5, 0.5, 0.5]], [0.1, 0.2]),
    ],
)
def test_bad_packing_input_raises_input_error(call):
    with pytest.raises(InputError):
        call()


# ------------------------------------------------------------------------------------ orientations


def test_random_quaternions_are_uniform_on_so3():
    n = 100_000
    q = random_quaternions(n, 7)
    assert q.shape == (n, 4)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    mats = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()
    # Haar measure: every entry has mean 0 and variance 1/3
    assert np.all(np.abs(mats.mean(axis=0)) < 4.0 * math.sqrt(1.0 / 3.0 / n))
    assert np.allclose((mats**2).mean(axis=0), 1.0 / 3.0, atol=0.01)
    # rotation angle t has CDF (t - sin t) / pi on [0, pi]
    angle = 2.0 * np.arccos(np.clip(np.abs(q[:, 0]), 0.0, 1.0))
    assert stats.kstest(angle, lambda t: (t - np.sin(t)) / np.pi).pvalue > 1e-3
    assert np.array_equal(q, random_quaternions(n, 7))


# ----------------------------------------------------------------------------------- fill by volume


def test_count_for_volume_constant_spheres_is_exact():
    r = 0.005
    v = 4.0 / 3.0 * math.pi * r**3
    assert count_for_volume(Constant(r), 4.0 / 3.0 * math.pi, 1000.4 * v, 0) == 1000
    assert count_for_volume(Constant(r), 4.0 / 3.0 * math.pi, 1000.6 * v, 0) == 1001


def test_count_for_volume_polydisperse_hits_the_target():
    d = Uniform(0.002, 0.006)
    target = 2e-3  # m^3
    n, sizes = count_for_volume(d, 4.0 / 3.0 * math.pi, target, 8, return_sizes=True)
    assert sizes.shape == (n,)
    volume = (4.0 / 3.0 * math.pi * sizes**3).sum()
    assert abs(volume - target) <= 4.0 / 3.0 * math.pi * 0.006**3  # within one particle
    # the count agrees with target / (4/3 pi E[r^3]), E[r^3] = (b^4 - a^4) / (4 (b - a)), to sampling error
    expected = target / (4.0 / 3.0 * math.pi * (0.006**4 - 0.002**4) / (4 * 0.004))
    assert n == pytest.approx(expected, rel=0.05)
    with pytest.raises(InputError):
        count_for_volume(d, 4.0 / 3.0 * math.pi, -1.0, 0)


def test_demo_stage_fills_the_cylinder_to_the_requested_solid_volume(tmp_path):
    from wheelloader.dem.demo import insertion_demo_stage as demo_stage

    res = demo_stage(tmp_path, quick=True)
    assert res["placed_count"] == res["requested_count"]
    # count_for_volume stops within one particle (r <= 7 mm) of 30 % of pi 0.15^2 0.075 m^3
    volume = math.pi * 0.15**2 * 0.075
    assert res["region_volume_m3"] == pytest.approx(volume)
    assert abs(res["solid_fraction"] - 0.30) * volume <= 4.0 / 3.0 * math.pi * 0.007**3
    assert res["mean_radius_sampled_m"] == pytest.approx(res["mean_radius_analytic_m"], rel=0.01)
    m = meshio.read(tmp_path / "insertion_packing.vtu")
    assert m.points.shape == (res["placed_count"], 3)
