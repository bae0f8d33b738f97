"""Catalog classes: provenance, ISO capacities vs spec, kinematic criteria, SAE J732 breakout."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import BaseModel

from wheelloader.bucket import CLASS_NAMES, Bucket, Machine, ZBarLinkage, catalog, class_config, load_class

LIUGONG_856_BREAKOUT_N = 160e3  # REFERENCES.md, Machines: LiuGong 856 / 856III breakout force 160 kN
LIUGONG_856_DUMP_HEIGHT_M = 3.10  # REFERENCES.md, Machines: LiuGong 856 dump height


def leaves(model, prefix=""):
    out = []
    for name, value in model:
        path = f"{prefix}{name}"
        if isinstance(value, BaseModel):
            out += leaves(value, path + ".")
        else:
            out.append((path, value))
    return out


def test_catalog_lists_the_seven_classes_in_order():
    rows = catalog()
    assert [r["class"] for r in rows] == ["3t", "5t", "7t", "9t", "12t", "15t", "35t"]
    loads = [r["rated_load_kg"] for r in rows]
    assert loads == [3000, 5000, 7000, 9000, 12000, 15000, 35000]


@pytest.mark.parametrize("name", CLASS_NAMES)
def test_every_value_has_a_source_or_is_marked_designed(name):
    cfg = class_config(name)
    for section in ("vehicle", "bucket", "linkage"):
        for path, value in leaves(getattr(cfg, section), section + "."):
            if value is None:
                continue
            assert path in cfg.provenance, path
            prov = cfg.provenance[path]
            assert prov == "designed" or prov.startswith(("designed:", "source:"))


def test_paper_machine_figures_are_sourced():
    m = load_class("5t")
    assert m.bucket_width == 2.88 and m.bucket_depth == 1.1407  # PAPER.md section 3
    prov = m.config.provenance
    assert prov["bucket.inner_width"].startswith("source:")
    assert prov["vehicle.breakout_rating"].startswith("source:")
    assert all(v.startswith("designed") for v in class_config("35t").provenance.values())


@pytest.mark.parametrize("name", CLASS_NAMES)
def test_heaped_capacity_matches_spec_within_3_percent(name):
    m = load_class(name)
    assert m.bucket.capacity.heaped_m3 == pytest.approx(m.vehicle.spec_capacity, rel=0.03)


@pytest.mark.parametrize("name", CLASS_NAMES)
def test_kinematic_criteria(name):
    m = load_class(name)
    r = m.ratings()
    # boom lowest: bucket floor level with the cutting-edge bottom on the ground (SAE J732: within 20 mm)
    assert abs(r["dig_floor_height_m"]) <= 0.020
    assert abs(r["dig_bucket_angle_deg"]) <= 0.5
    assert r["tilt_back_ground_deg"] >= 40.0
    assert r["tilt_back_carry_deg"] >= 40.0
    assert r["dump_angle_max_deg"] >= 45.0
    assert r["level_lift_deviation_deg"] <= 5.0
    assert r["dump_clearance_m"] > 0.5 * r["hinge_pin_height_max_m"]


@pytest.mark.parametrize("name", CLASS_NAMES)
def test_bucket_clears_the_front_tyre_over_all_strokes(name):
    """The bucket is wider than the track: in side view its outline must stay outside the front
    tyre circle for every reachable stroke pair (racked fully back at the ground is the worst)."""
    from wheelloader.errors import InputError

    m = load_class(name)
    r = m.vehicle.tyre_rolling_radius
    outline = m.bucket._section["outer"]
    s1max, s2max = m.linkage.stroke_limits
    n_ok = 0
    for s1 in np.linspace(0, s1max, 8):
        for s2 in np.linspace(0, s2max, 8):
            try:
                pose = m.linkage.solve(s1, s2)
            except InputError:
                continue
            n_ok += 1
            pts = np.array([pose.bucket_point(p) for p in outline])
            assert np.min(np.hypot(pts[:, 0], pts[:, 1] - r)) > r, (s1, s2)
    assert n_ok >= 40


def test_breakout_of_the_5t_class_against_liugong_rating():
    """Consistency with the public figures, not an independent prediction: the 5 t tilt bore and
    the dump clearance were design targets (examples/bucket/design_catalog.py, validation doc)."""
    r = load_class("5t").ratings()
    assert r["breakout_force_tilt_N"] == pytest.approx(LIUGONG_856_BREAKOUT_N, rel=0.15)
    assert r["dump_clearance_m"] == pytest.approx(LIUGONG_856_DUMP_HEIGHT_M, rel=0.05)


def test_breakout_by_free_body_diagram():
    """Tilt circuit at relief, weights aside: rocker moments about F give the link tension,
    bucket moments about the hinge G give the vertical force 100 mm behind the tip."""
    m = load_class("5t")
    lk = m.linkage
    p = lk.solve(*m.dig_strokes).points
    cyl = lk.design.tilt_cylinder
    f_cyl = cyl.relief_pressure * cyl.count * math.pi * cyl.bore ** 2 / 4

    def cross(a, b):
        return a[0] * b[1] - a[1] * b[0]

    u_eh = (p["H"] - p["E"]) / np.linalg.norm(p["H"] - p["E"])
    u_kj = (p["J"] - p["K"]) / np.linalg.norm(p["J"] - p["K"])
    # rocker: cylinder pushes H along u_eh, link pulls K along +u_kj with tension t
    t = -f_cyl * cross(p["H"] - p["F"], u_eh) / cross(p["K"] - p["F"], u_kj)
    # bucket (floor level, body x = world x): link pulls J along -u_kj; load pushes down F at the point
    lever = m.bucket.cutting_edge[0] - 0.100
    f_hand = cross(p["J"] - p["G"], -t * u_kj) / lever
    # the same machine with weightless members and bucket: breakout() must equal the hand value
    d = lk.design
    weightless = d.model_copy(update={
        "boom_mass": 0.0, "rocker_mass": 0.0, "link_mass": 0.0,
        "lift_cylinder": d.lift_cylinder.model_copy(update={"mass": 0.0}),
        "tilt_cylinder": d.tilt_cylinder.model_copy(update={"mass": 0.0})})
    m0 = Machine(m.config)
    m0.linkage = ZBarLinkage(weightless, bucket_mass=0.0)
    assert m0.dig_strokes == pytest.approx(m.dig_strokes, abs=1e-12)
    assert m0.breakout()["breakout_force_tilt_N"] == pytest.approx(f_hand, rel=1e-9)
    assert m.breakout()["breakout_force_tilt_N"] < f_hand  # the machine lifts its own bucket too


def test_breakout_grows_with_class():
    forces = [load_class(n).ratings()["breakout_force_tilt_N"] for n in CLASS_NAMES]
    assert all(b > a for a, b in zip(forces[:-1], forces[1:], strict=True))


def test_mesh_capacity_of_catalog_buckets():
    from wheelloader.bucket import mesh_capacity

    for name in ("3t", "35t"):
        b: Bucket = load_class(name).bucket
        got = mesh_capacity(b.mesh("coarse"), spacing=0.01 * math.sqrt(b.capacity.struck_m3))
        assert got["struck_capacity_m3"] == pytest.approx(b.capacity.struck_m3, rel=0.01)
