"""Measured shoveling curves: reader, averaging of repeats, features, comparisons.

Truths: analytic curves (a half sine F = A sin(pi t / T) has its peak A at T/2, time mean
2A/pi and mean rise 2A/T; the centred mean of 2h+1 samples of a sine at its crest is
A sin((2h+1) a / 2) / ((2h+1) sin(a / 2)) with a the phase step), constant offsets between
repeats (their mean and sample std are known exactly), p A by hand from the bore and rod
diameters, travel = v t; and, on a real excerpt of wheel-loader signals
(tests/data/curves/lab4_excerpt.csv, provenance in its header), features recomputed with plain
numpy on the raw arrays.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from wheelloader.bucket import load_class
from wheelloader.calibration.curves import (
    FEATURES,
    MeasuredCurves,
    curve_features,
    curve_rms,
    peak_error,
    read_curves,
    resample,
)
from wheelloader.errors import InputError
from wheelloader.shovel.path import Trajectory

LAB4 = Path(__file__).resolve().parents[1] / "data" / "curves" / "lab4_excerpt.csv"
LAB4_DT = 0.05  # s, the sample interval assumed in the excerpt's header

A, T = 2.0e5, 2.0  # N, s: half-sine test curve


@pytest.fixture(scope="module")
def machine():
    return load_class("5t")


def write_csv(path: Path, columns: dict[str, list | np.ndarray], *, bom: bool = False,
              comment: str | None = "# synthetic shoveling test") -> Path:
    """Write columns as a CSV; None or NaN cells are left empty."""
    names = list(columns)
    n = len(next(iter(columns.values())))
    lines = [comment] if comment else []
    lines.append(",".join(names))
    for i in range(n):
        cells = []
        for name in names:
            v = columns[name][i]
            cells.append("" if v is None or (isinstance(v, float) and math.isnan(v)) else repr(float(v)))
        lines.append(",".join(cells))
    text = "\n".join(lines) + "\n"
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode("utf-8"))
    return path


def base_columns(n: int = 201, t0: float = 0.0) -> dict[str, np.ndarray]:
    t = t0 + np.linspace(0.0, T, n)
    f = A * np.sin(np.pi * (t - t0) / T)
    return {"time_s": t, "speed_mps": np.full(n, 0.5), "lift_stroke_m": np.linspace(0.1, 0.6, n),
            "tilt_stroke_m": np.linspace(0.05, 0.5, n), "lift_force_N": f, "tilt_force_N": -0.5 * f}


def expect_error(match_all: list[str], func, *args, **kwargs) -> InputError:
    with pytest.raises(InputError) as info:
        func(*args, **kwargs)
    message = str(info.value)
    for part in match_all:
        assert part in message, (part, message)
    return info.value


# ----- features on analytic curves ------------------------------------------------------------
def test_half_sine_features_without_smoothing_equal_the_analytic_values():
    t = np.linspace(0.0, T, 201)
    f = A * np.sin(np.pi * t / T)
    feats = curve_features(t, f, -0.5 * f, window=0.0)
    assert tuple(feats) == FEATURES
    assert feats["lift_peak_N"] == pytest.approx(A, rel=1e-12)
    assert feats["lift_peak_time_s"] == pytest.approx(T / 2, abs=1e-12)
    # trapezoidal mean of the sampled sine: 2A/pi up to the rule's O(h^2) error (h = 0.01 s)
    assert feats["lift_mean_N"] == pytest.approx(2 * A / math.pi, rel=1e-4)
    assert feats["lift_rise_N_per_s"] == pytest.approx(A / (T / 2), rel=1e-12)
    # a pulling cylinder: the peak is reported as a magnitude, the mean keeps its sign
    assert feats["tilt_peak_N"] == pytest.approx(0.5 * A, rel=1e-12)
    assert feats["tilt_mean_N"] == pytest.approx(-A / math.pi, rel=1e-4)
    assert feats["tilt_rise_N_per_s"] == pytest.approx(0.5 * A / (T / 2), rel=1e-12)


def test_smoothed_peak_equals_the_centred_mean_of_the_sine_at_its_crest():
    dt = 0.01
    t = np.arange(0.0, T + dt / 2, dt)
    f = A * np.sin(np.pi * t / T)
    feats = curve_features(t, f, f, window=0.1)  # 0.1 s / 0.01 s = 10 -> 11 samples (odd, centred)
    w, a = 11, math.pi * dt / T
    assert feats["lift_peak_N"] == pytest.approx(A * math.sin(w * a / 2) / (w * math.sin(a / 2)), rel=1e-12)
    assert feats["lift_peak_time_s"] == pytest.approx(T / 2, abs=1e-12)


def test_features_are_insensitive_to_a_time_shift_that_breaks_a_sampled_comparison():
    t = np.linspace(0.0, 4.0, 401)
    pulse = lambda t0: A * np.exp(-(((t - t0) / 0.3) ** 2))  # noqa: E731
    f1, f2 = pulse(1.5), pulse(1.8)  # the same pulse, 0.3 s later
    a, b = curve_features(t, f1, f1, 0.1), curve_features(t, f2, f2, 0.1)
    assert b["lift_peak_N"] == pytest.approx(a["lift_peak_N"], rel=1e-6)
    assert b["lift_mean_N"] == pytest.approx(a["lift_mean_N"], rel=1e-6)  # both pulses end well inside
    assert b["lift_peak_time_s"] - a["lift_peak_time_s"] == pytest.approx(0.3, abs=1e-9)
    # while the sample-by-sample difference is a large fraction of the peak: for two Gaussians
    # of width s a distance d apart, integral (f1 - f2)^2 dt = 2 A^2 s sqrt(pi/2) (1 - exp(-d^2/(2 s^2)))
    s, d = 0.3, 0.3
    rms = math.sqrt(2 * A ** 2 * s * math.sqrt(math.pi / 2) * (1 - math.exp(-d ** 2 / (2 * s ** 2)))
                    / (t.size * 0.01))  # mean over the 401 samples of 0.01 s
    assert curve_rms(t, f1, t, f2) == pytest.approx(rms, rel=1e-6)
    assert rms > 0.25 * A


def test_nonuniform_grid_needs_resampling_before_smoothing():
    t = np.array([0.0, 0.1, 0.3, 0.35, 0.6])
    f = np.array([0.0, 1.0, 3.0, 2.0, 0.0])
    expect_error(["uniform", "resample"], curve_features, t, f, f, 0.1)
    # without smoothing any increasing grid works: the peak is the largest sample
    assert curve_features(t, f, f, 0.0)["lift_peak_N"] == 3.0


# ----- comparisons ------------------------------------------------------------------------------
def test_curve_rms_uses_the_overlap_and_interpolates_b_onto_a():
    ta = np.linspace(0.0, 10.0, 101)
    tb = np.linspace(5.0, 20.0, 16)
    fa = 2.0 * ta
    fb = 2.0 * tb + (tb - 5.0)  # linear, so interpolation onto a is exact
    inside = ta[(ta >= 5.0) & (ta <= 10.0)]
    assert curve_rms(ta, fa, tb, fb) == pytest.approx(math.sqrt(np.mean((inside - 5.0) ** 2)), rel=1e-12)
    expect_error(["overlap"], curve_rms, ta, fa, tb + 20.0, fb)


def test_peak_error_is_relative_to_the_reference_curve():
    t = np.linspace(0.0, T, 201)
    f = A * np.sin(np.pi * t / T)
    assert peak_error(t, f, t, 1.1 * f) == pytest.approx(0.1, rel=1e-12)
    assert peak_error(t, f, t, -0.8 * f) == pytest.approx(-0.2, rel=1e-12)  # magnitudes compared
    expect_error(["non-zero peak"], peak_error, t, 0 * f, t, f)


def test_resample_is_exact_on_a_linear_curve_and_refuses_to_extrapolate():
    t = np.linspace(0.0, 1.0, 11)
    grid = np.array([0.0, 0.123, 0.5, 0.987, 1.0])
    assert np.allclose(resample(t, 3.0 * t - 1.0, grid), 3.0 * grid - 1.0, rtol=0, atol=1e-12)
    expect_error(["grid", "no extrapolation"], resample, t, t, np.array([0.5, 1.2]))


# ----- reading and averaging ------------------------------------------------------------------
def test_repeats_with_known_offsets_give_the_analytic_mean_and_std(tmp_path, machine):
    offsets = np.array([-1000.0, 0.0, 2500.0])  # N, added to the lift force of each repeat
    stroke_shift = np.array([0.0, 0.01, 0.05])  # m
    paths = []
    for k, (c, ds) in enumerate(zip(offsets, stroke_shift, strict=True)):
        cols = base_columns(t0=10.0 * k)  # a logger clock that does not start at 0
        cols["lift_force_N"] = cols["lift_force_N"] + c
        cols["lift_stroke_m"] = cols["lift_stroke_m"] + ds
        paths.append(write_csv(tmp_path / f"run{k}.csv", cols))
    mc = read_curves(paths, machine)
    t = np.linspace(0.0, T, 201)
    sine = A * np.sin(np.pi * t / T)
    assert mc.repeats == 3 and mc.sources == tuple(str(p) for p in paths)
    assert np.allclose(mc.time, t, rtol=0, atol=1e-12)
    assert np.allclose(mc.lift_force, sine + offsets.mean(), rtol=0, atol=1e-6)
    assert np.allclose(mc.lift_force_std, np.std(offsets, ddof=1), rtol=0, atol=1e-6)
    assert np.allclose(mc.tilt_force, -0.5 * sine, rtol=0, atol=1e-6)
    assert np.allclose(mc.tilt_force_std, 0.0, rtol=0, atol=1e-6)
    assert np.allclose(mc.lift_stroke, np.linspace(0.1, 0.6, 201) + stroke_shift.mean(), rtol=0, atol=1e-12)
    assert np.allclose(mc.travel, 0.5 * t, rtol=0, atol=1e-12)
    # spread of the features across the repeats: the offsets move peak and mean one for one
    spread = mc.feature_spread(window=0.0)
    assert spread["lift_peak_N"] == pytest.approx(np.std(offsets, ddof=1), rel=1e-9)
    assert spread["lift_mean_N"] == pytest.approx(np.std(offsets, ddof=1), rel=1e-9)
    assert spread["lift_peak_time_s"] == 0.0 and spread["tilt_peak_N"] == pytest.approx(0.0, abs=1e-6)
    feats = mc.features(window=0.0)
    assert feats["lift_peak_N"] == pytest.approx(A + offsets.mean(), rel=1e-9)
    json.dumps(mc.to_dict())  # JSON-ready, private per-repeat arrays left out
    assert "_lift_runs" not in mc.to_dict()


def test_one_file_has_zero_spread_and_gives_the_trajectory(tmp_path):
    path = write_csv(tmp_path / "single.csv", base_columns())
    mc = read_curves(path)
    assert mc.repeats == 1
    assert np.all(mc.lift_force_std == 0.0) and np.all(mc.tilt_force_std == 0.0)
    assert set(mc.feature_spread().values()) == {0.0}
    traj = mc.trajectory()
    assert isinstance(traj, Trajectory) and traj.source == str(path)
    assert traj.duration == pytest.approx(T, abs=1e-12)
    assert np.array_equal(traj.lift_stroke, mc.lift_stroke) and np.array_equal(traj.travel, mc.travel)


def test_pressures_become_forces_with_the_bore_areas_by_hand(tmp_path, machine):
    n = 5
    p_head = np.array([1e6, 5e6, 12e6, 15e6, 2e6])  # Pa
    p_rod = np.array([0.5e6, 0.5e6, 1e6, 0.0, 3e6])  # Pa
    cols = {"time_s": np.arange(n) * 0.1, "travel_m": np.arange(n) * 0.05,
            "lift_stroke_m": np.full(n, 0.2), "tilt_stroke_m": np.full(n, 0.1),
            "lift_pressure_Pa": p_head, "lift_rod_pressure_Pa": p_rod, "tilt_pressure_Pa": p_head}
    mc = read_curves([write_csv(tmp_path / "p.csv", cols)], machine)
    lift, tilt = machine.linkage.design.lift_cylinder, machine.linkage.design.tilt_cylinder
    head_lift = lift.count * math.pi / 4 * lift.bore ** 2
    annulus_lift = lift.count * math.pi / 4 * (lift.bore ** 2 - lift.rod ** 2)
    head_tilt = tilt.count * math.pi / 4 * tilt.bore ** 2
    assert np.allclose(mc.lift_force, p_head * head_lift - p_rod * annulus_lift, rtol=1e-12, atol=0)
    assert np.allclose(mc.tilt_force, p_head * head_tilt, rtol=1e-12, atol=0)
    # 5 t loader: two 158 mm lift cylinders -> 0.03921 m^2 of piston, at 12 MPa 470.6 kN less rod side
    assert mc.lift_force[2] == pytest.approx(12e6 * 0.0392134 - 1e6 * 0.0267711, rel=1e-4)


def test_speed_is_integrated_by_the_trapezoidal_rule(tmp_path):
    t = np.array([0.0, 0.1, 0.25, 0.4, 0.8, 1.0])  # uneven steps
    cols = {"time_s": t, "lift_stroke_m": np.full(6, 0.1), "tilt_stroke_m": np.full(6, 0.1),
            "lift_force_N": np.ones(6), "tilt_force_N": np.ones(6)}
    const = read_curves([write_csv(tmp_path / "v.csv", {**cols, "speed_mps": np.full(6, 0.8)})])
    assert np.allclose(const.travel, 0.8 * t, rtol=0, atol=1e-12)
    ramp = read_curves([write_csv(tmp_path / "a.csv", {**cols, "speed_mps": 1.5 * t})])
    assert np.allclose(ramp.travel, 0.75 * t ** 2, rtol=0, atol=1e-12)  # exact for a linear speed
    moved = read_curves([write_csv(tmp_path / "x.csv", {**cols, "travel_m": 3.0 + 0.5 * t})])
    assert np.allclose(moved.travel, 0.5 * t, rtol=0, atol=1e-12)  # travel from its first row


def test_a_byte_order_mark_is_stripped(tmp_path):
    plain = read_curves([write_csv(tmp_path / "plain.csv", base_columns(), comment=None)])
    marked = read_curves([write_csv(tmp_path / "marked.csv", base_columns(), comment=None, bom=True)])
    assert np.array_equal(plain.lift_force, marked.lift_force) and np.array_equal(plain.time, marked.time)
    # errors in a marked file still name the user's file, not a temporary copy
    cols = base_columns()
    cols["tilt_stroke_m"][4] = -1.0
    path = write_csv(tmp_path / "bad_marked.csv", cols, comment=None, bom=True)
    expect_error([str(path), "row 5", "tilt_stroke_m"], read_curves, [path])


# ----- bad input ---------------------------------------------------------------------------------
def _bad(cols: dict, **change) -> dict:
    out = {k: np.array(v, dtype=float) for k, v in cols.items()}
    for k, v in change.items():
        if v is None:
            out.pop(k)
        else:
            out[k] = v
    return out


def test_pressures_without_a_machine_are_refused(tmp_path):
    cols = _bad(base_columns(), lift_force_N=None, lift_pressure_Pa=np.full(201, 5e6))
    path = write_csv(tmp_path / "pressure.csv", cols)
    expect_error([str(path), "lift_pressure_Pa",
                  "pressures need the cylinders' bore areas: give the loader class"], read_curves, [path])


def test_a_stroke_outside_the_cylinder_range_names_row_value_and_range(tmp_path, machine):
    cols = base_columns()
    cols["lift_stroke_m"][6] = 1.2  # the 5 t lift stroke is 1.0709 m
    path = write_csv(tmp_path / "stroke.csv", cols)
    err = expect_error([str(path), "row 7", "lift_stroke_m", "1.2", "[0, 1.071] m"],
                       read_curves, [path], machine)
    assert err.row == 7 and err.field == "lift_stroke_m"
    assert read_curves([path]).lift_stroke[6] == 1.2  # without a machine there is no stroke limit


@pytest.mark.parametrize("case, change, parts", [
    ("missing column", {"tilt_stroke_m": None}, ["missing column 'tilt_stroke_m'"]),
    ("no force or pressure", {"tilt_force_N": None}, ["missing column 'tilt_force_N' or 'tilt_pressure_Pa'"]),
    ("force and pressure", {"lift_pressure_Pa": np.full(201, 1e6)}, ["lift_force_N", "lift_pressure_Pa",
                                                                     "not both"]),
    ("rod pressure alone", {"tilt_force_N": None, "tilt_rod_pressure_Pa": np.full(201, 1e6)},
     ["tilt_rod_pressure_Pa", "tilt_pressure_Pa"]),
    ("travel and speed", {"travel_m": np.linspace(0, 1, 201)}, ["row 1", "travel_m/speed_mps", "not both"]),
    ("neither travel nor speed", {"speed_mps": None}, ["missing column 'travel_m' or 'speed_mps'"]),
    ("time not increasing", {"time_s": np.r_[0.0, 0.1, 0.1, np.linspace(0.3, 2.0, 198)]},
     ["row 3", "time_s", "strictly increasing"]),
    ("empty force cell", {"lift_force_N": np.r_[np.ones(9), np.nan, np.ones(191)]},
     ["row 10", "lift_force_N", "every row"]),
])
def test_bad_files_raise_one_input_error_naming_file_and_row_or_field(tmp_path, case, change, parts):
    path = write_csv(tmp_path / f"{case.replace(' ', '_')}.csv", _bad(base_columns(), **change))
    expect_error([str(path), *parts], read_curves, [path])


def test_a_non_numeric_cell_names_its_row(tmp_path):
    path = write_csv(tmp_path / "text.csv", base_columns())
    lines = path.read_text().splitlines()  # comment, header, data rows
    cells = lines[4].split(",")
    cells[lines[1].split(",").index("lift_stroke_m")] = "abc"  # data row 3
    lines[4] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    expect_error([str(path), "row 3", "lift_stroke_m", "'abc'"], read_curves, [path])


def test_fewer_than_three_rows_and_no_files(tmp_path):
    cols = {k: v[:2] for k, v in base_columns().items()}
    path = write_csv(tmp_path / "short.csv", cols)
    expect_error([str(path), "2 data rows", "at least 3"], read_curves, [path])
    expect_error(["paths", "at least one"], read_curves, [])


def test_repeats_on_different_time_grids_name_both_files_the_row_and_the_values(tmp_path):
    a = write_csv(tmp_path / "a.csv", base_columns())
    cols = base_columns()
    cols["time_s"][2] += 2e-6  # beyond the 1e-6 s tolerance
    b = write_csv(tmp_path / "b.csv", cols)
    err = expect_error([str(a), str(b), "row 3", "0.020002", "0.02 s"], read_curves, [a, b])
    assert err.row == 3
    cols["time_s"][2] -= 1.5e-6  # 0.5e-6 s off: within tolerance
    ok = write_csv(tmp_path / "ok.csv", cols)
    assert read_curves([a, ok]).repeats == 2
    short = write_csv(tmp_path / "short.csv", {k: v[:150] for k, v in base_columns().items()})
    expect_error([str(a), str(short), "150 data rows", "201", "row 151"], read_curves, [a, short])


def test_measured_curves_refuse_arrays_of_different_length():
    z = np.zeros(4)
    with pytest.raises(InputError, match="travel"):
        MeasuredCurves(z, np.zeros(3), z, z, z, z, z, z, repeats=1, sources=("x",))


# ----- real, noisy data ---------------------------------------------------------------------------
def read_lab4_signals(path: Path) -> dict[str, np.ndarray]:
    """The excerpt's columns as float arrays (comment lines skipped)."""
    with path.open(encoding="utf-8") as fh:
        rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    values = np.array(rows[1:], dtype=float)
    return {name: values[:, j] for j, name in enumerate(rows[0])}


def digging_cycles(flag: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) sample ranges where the digging flag is 1."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], flag.astype(int), [0]])))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def centred_mean(values: np.ndarray, half: int) -> np.ndarray:
    """Moving average over samples i-half..i+half, fewer at the ends (plain loop)."""
    return np.array([values[max(0, i - half):i + half + 1].mean() for i in range(values.size)])


def test_lab4_excerpt_cycles_and_features_match_plain_numpy():
    d = read_lab4_signals(LAB4)
    assert d["sample"].size == 889 and np.array_equal(d["sample"], np.arange(889))
    cycles = digging_cycles(d["digging"])
    assert cycles == [(44, 185), (489, 692)]  # as the excerpt's header states
    window = 0.25  # s: 5 samples at the assumed 0.05 s
    for start, stop in cycles:
        t = d["sample"][start:stop] * LAB4_DT
        lift, tilt = d["lift_force_N"][start:stop], d["tilt_force_N"][start:stop]
        feats = curve_features(t, lift, tilt, window)
        assert all(np.isfinite(v) for v in feats.values())
        for cyl, raw in (("lift", lift), ("tilt", tilt)):
            s = centred_mean(raw, 2)
            i = int(np.argmax(np.abs(s)))
            assert feats[f"{cyl}_peak_N"] == pytest.approx(np.abs(s).max(), rel=1e-12)
            assert feats[f"{cyl}_peak_time_s"] == pytest.approx(t[i], abs=1e-12)
            assert t[0] <= feats[f"{cyl}_peak_time_s"] <= t[-1]
            assert feats[f"{cyl}_mean_N"] == pytest.approx(np.trapezoid(s, t) / (t[-1] - t[0]), rel=1e-12)
            assert feats[f"{cyl}_rise_N_per_s"] == pytest.approx(
                np.sign(s[i]) * (s[i] - s[0]) / (t[i] - t[0]), rel=1e-12)
            # a digging cycle of a real loader: the cylinder pushes (hundreds of kN), peak > mean > 0
            assert 1e5 < feats[f"{cyl}_mean_N"] < feats[f"{cyl}_peak_N"] < 2e6


def test_lab4_features_survive_white_noise_of_five_percent_of_the_peak():
    d = read_lab4_signals(LAB4)
    window = 0.25  # s
    for start, stop in digging_cycles(d["digging"]):
        t = d["sample"][start:stop] * LAB4_DT
        lift, tilt = d["lift_force_N"][start:stop], d["tilt_force_N"][start:stop]
        clean = curve_features(t, lift, tilt, window)
        smoothed, raw = [], []
        for seed in range(20):
            rng = np.random.default_rng(seed)
            noisy_lift = lift + rng.normal(0.0, 0.05 * clean["lift_peak_N"], lift.size)
            noisy_tilt = tilt + rng.normal(0.0, 0.05 * clean["tilt_peak_N"], tilt.size)
            noisy = curve_features(t, noisy_lift, noisy_tilt, window)
            smoothed.append(max(abs(noisy[f"{c}_peak_N"] / clean[f"{c}_peak_N"] - 1)
                                for c in ("lift", "tilt")))
            raw.append(max(abs(np.abs(noisy_lift).max() / np.abs(lift).max() - 1),
                           abs(np.abs(noisy_tilt).max() / np.abs(tilt).max() - 1)))
            for c in ("lift", "tilt"):  # the time mean averages the noise out: within 4 standard
                standard_error = 0.05 * clean[f"{c}_peak_N"] / math.sqrt(t.size)  # errors of a mean
                assert abs(noisy[f"{c}_mean_N"] - clean[f"{c}_mean_N"]) < 4 * standard_error
        assert np.median(smoothed) < 0.03
        assert np.median(smoothed) < np.median(raw)  # the moving average is what makes the peak robust
