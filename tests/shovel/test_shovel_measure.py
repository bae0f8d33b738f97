"""Measurements of a pass against closed forms, and bad input refused before any DEM step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from wheelloader.calibration.material import load_bulk_material
from wheelloader.cli import app
from wheelloader.constants import GRAVITY
from wheelloader.errors import InputError
from wheelloader.shovel import PileSpec, build_pile
from wheelloader.shovel.measure import plate_points, side_plate_load, smooth


def test_moving_average_of_a_line_is_the_line_and_of_a_spike_is_spread():
    x = np.linspace(0.0, 1.0, 101)
    # a centred average keeps a straight line exactly (away from the shrinking ends)
    assert np.allclose(smooth(2.0 * x + 1.0, 11)[5:-5], (2.0 * x + 1.0)[5:-5], atol=1e-12)
    spike = np.zeros(101)
    spike[50] = 11.0
    out = smooth(spike, 11)
    assert out.max() == pytest.approx(1.0) and out.sum() == pytest.approx(11.0)


def test_side_plate_rule_on_a_buried_vertical_plate_matches_the_closed_form():
    """A vertical rectangular plate (height h, length l) fully below a level surface at depth
    z_top, moving along x: friction on 2 plates x 2 faces = 4 mu K0 rho g l (h z_top + h^2/2)."""
    h, length, top = 0.4, 0.6, 0.2
    outline = np.array([[0.0, -top - h], [length, -top - h], [length, -top], [0.0, -top]])
    pts, area = plate_points(outline, 0.005)
    phi, mu, rho = 35.0, 0.5, 1800.0
    T = 5
    f, m = side_plate_load(
        pts,
        area,
        np.zeros((0, 2)),
        0.01,
        0.02,
        np.linspace(0, 0.1, T),
        np.zeros(T),
        np.zeros(T),
        lambda x: np.zeros_like(x),
        rho,
        phi,
        mu,
        0.025,
    )
    k0 = 1.0 - math.sin(math.radians(phi))  # Jaky (1944)
    expected = 4 * mu * k0 * rho * GRAVITY * length * (h * top + h * h / 2)
    assert -f[2, 0] == pytest.approx(expected, rel=2e-3)
    assert f[2, 1] == pytest.approx(0.0, abs=1e-9)


def test_side_plate_edge_term_is_the_rankine_passive_pressure_on_the_edge():
    """The front edge only: 2 edges x K_p rho g h t ds at depth h."""
    edge = np.column_stack([np.zeros(20), -np.linspace(0.05, 0.5, 20)])
    ds = 0.45 / 19
    phi, rho, t = 30.0, 1800.0, 0.02
    T = 3
    f, _ = side_plate_load(
        np.zeros((0, 2)),
        0.0,
        edge,
        ds,
        t,
        np.linspace(0, 0.05, T),
        np.zeros(T),
        np.zeros(T),
        lambda x: np.zeros_like(x),
        rho,
        phi,
        0.4,
        0.025,
    )
    kp = (1 + math.sin(math.radians(phi))) / (1 - math.sin(math.radians(phi)))  # Rankine
    expected = 2 * kp * rho * GRAVITY * t * ds * np.sum(-edge[:, 1])
    assert -f[1, 0] == pytest.approx(expected, rel=1e-9)


@pytest.fixture(scope="module")
def ore():
    return load_bulk_material("examples/materials/ore.yaml")


def test_slice_narrower_than_four_particle_lengths_is_refused(ore):
    spec = PileSpec(slice_width=0.1, scale=4.0)  # 4 lengths = 4 x 0.0748 m
    with pytest.raises(InputError, match="slice_width.*4 particle lengths"):
        build_pile(spec, ore)


def test_pile_too_many_particles_is_refused_before_any_step(ore):
    spec = PileSpec(slice_width=2.0, height=3.0, scale=1.0, max_particles=10_000)
    with pytest.raises(InputError, match="max_particles"):
        build_pile(spec, ore)


def test_pile_spec_needs_one_width():
    with pytest.raises(ValueError, match="exactly one"):
        PileSpec(slice_width=None, full_width=None)


def _simulate(tmp_path, *options: str, out: str | None = None):
    """``wheelloader shovel simulate`` on the example ore with ``options``; returns the result."""
    args = ["shovel", "simulate", "--material", "examples/materials/ore.yaml", "--out",
            out or str(tmp_path / "o"), "--cache", str(tmp_path / "c"), *options]
    return CliRunner().invoke(app, args)


def test_cli_bad_slice_width_exits_2_without_traceback(tmp_path):
    res = _simulate(tmp_path, "--slice-width", "0.05")
    assert res.exit_code == 2
    assert "slice_width" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_cli_out_pointing_at_a_file_exits_2(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    res = _simulate(tmp_path, out=str(f))
    assert res.exit_code == 2 and "--out" in res.output


def test_cli_trajectory_stroke_out_of_range_exits_2(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("time_s,travel_m,lift_stroke_m,tilt_stroke_m\n0,0,0,0.2\n1,0.5,0,9.0\n")
    res = _simulate(tmp_path, "--trajectory", str(p))
    assert res.exit_code == 2 and "row 2" in res.output
