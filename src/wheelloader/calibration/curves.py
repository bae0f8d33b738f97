"""Measured shoveling curves: reader, averaging of repeats, features (SI units: s, m, N, Pa).

The mechanical calibration (PAPER section 5, steps 4-5) drives the DEM bucket with the
cylinder displacements and vehicle speed measured on a machine and fits the particle-bucket
interaction so that the simulated lift- and tilt-cylinder force curves match the measured
ones; each test is repeated about five times and the repeats are averaged. This module is
the measurement side: :func:`read_curves` reads the repeats of one test, checks that they
share one time grid, averages them and keeps their spread (:class:`MeasuredCurves`);
:func:`curve_features` reduces a pair of force curves to a few numbers the calibration
compares; :func:`curve_rms`, :func:`peak_error` and :func:`resample` compare a simulated
curve with the measured one.

CSV format of one repeat (``#`` comment lines allowed, header required, one row per sample,
SI units; conventions of :func:`wheelloader.bucket.trajectory.read_strokes`):

* ``time_s`` [s], strictly increasing; each file's time is taken from its first row;
* exactly one of ``travel_m`` [m] (vehicle travel, taken from its first row) and
  ``speed_mps`` [m/s] (integrated by the trapezoidal rule from 0); a file filling both is
  refused, not read with one of them ignored;
* ``lift_stroke_m``, ``tilt_stroke_m`` [m], cylinder strokes from fully retracted (within the
  machine's ``linkage.stroke_limits`` when a machine is given);
* per cylinder (``lift``, ``tilt``) either the circuit force ``<cyl>_force_N`` [N] (push
  positive, as :func:`wheelloader.bucket.trajectory.cylinder_history`), or the head-side
  pressure ``<cyl>_pressure_Pa`` [Pa] with optional rod-side ``<cyl>_rod_pressure_Pa`` [Pa];
  pressures become F = p_head A_head - p_rod A_annulus with the machine's circuit areas
  (``machine.linkage.design.<cyl>_cylinder.head_area`` / ``.annulus_area`` [m^2]).

A UTF-8 byte-order mark (spreadsheet export) is stripped. Bad input raises one
:class:`~wheelloader.errors.InputError` naming the file, the row or column and what is
allowed.

Why features. Repeats of a shoveling test never line up sample by sample: the operator
starts the crowd a few tenths of a second earlier or later, so the force curves are shifted
in time by about the width of their peaks, and a point-by-point average or difference of
sampled curves mixes that timing scatter with the force level. A peak and a time mean are
insensitive to such shifts (a time shift moves the peak but leaves its height and the mean
unchanged), and a centred moving average of ``window`` seconds (default 0.1 s) before taking
them removes the sample-to-sample noise of the pressure transducers, which would otherwise
bias a raw maximum upwards. The peak is also what the paper matches: "the peak cylinder force
coincides with the peak shovel force". :func:`curve_features` returns, per cylinder
(``lift``, ``tilt``), of the smoothed force s(t):

* ``<cyl>_peak_N`` [N]: max |s| (the magnitude; a pulling cylinder's peak is positive too);
* ``<cyl>_peak_time_s`` [s]: the time of that peak on the curve's time axis;
* ``<cyl>_mean_N`` [N]: the time mean of s over the whole curve, trapezoidal,
  integral(s dt) / (t_end - t_start) (signed);
* ``<cyl>_rise_N_per_s`` [N/s]: the mean slope from the start to the peak,
  sign(s_peak) (s_peak - s_start) / (t_peak - t_start) (0 if the peak is the first sample).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from ..results import Result
from ..shovel.measure import smooth
from ..shovel.path import Trajectory
from ..tables import Column, csv_header, read_csv
from ..validation import check_range

__all__ = [
    "MeasuredCurves",
    "read_curves",
    "curve_features",
    "FEATURES",
    "resample",
    "curve_rms",
    "peak_error",
    "TIME_TOLERANCE",
    "MIN_ROWS",
]

CYLINDERS = ("lift", "tilt")
#: Names of the features :func:`curve_features` returns, in order (units in the suffix).
FEATURES: tuple[str, ...] = tuple(
    f"{cyl}_{name}" for cyl in CYLINDERS for name in ("peak_N", "peak_time_s", "mean_N", "rise_N_per_s")
)
#: Largest difference [s] between the times of one row in two repeats of a test.
TIME_TOLERANCE = 1e-6
#: Fewest data rows [-] a curve file must have (a start, a peak and an end).
MIN_ROWS = 3
#: Relative spread of the time steps [-] up to which a grid counts as uniform for smoothing.
UNIFORM_STEP_TOLERANCE = 0.01
#: Gauge pressure bounds [Pa] of a pressure column: vacuum to 100 MPa.
PRESSURE_RANGE = (-101_325.0, 100e6)

_COLUMNS = [
    Column("time_s", "s", ge=0),
    Column("travel_m", "m", required=False),
    Column("speed_mps", "m/s", required=False, ge=-20, le=20),
    Column("lift_stroke_m", "m", ge=0),
    Column("tilt_stroke_m", "m", ge=0),
    *(Column(f"{cyl}_force_N", "N", required=False) for cyl in CYLINDERS),
    *(Column(f"{cyl}_{side}_Pa", "Pa", required=False, ge=PRESSURE_RANGE[0], le=PRESSURE_RANGE[1])
      for cyl in CYLINDERS for side in ("pressure", "rod_pressure")),
]


@dataclass(frozen=True)
class MeasuredCurves(Result):
    """The averaged repeats of one measured shoveling test (SI units).

    ``time`` (n,) [s] from 0, the common time grid of all repeats; ``travel`` (n,) [m]
    vehicle travel from 0, ``lift_stroke`` and ``tilt_stroke`` (n,) [m], and ``lift_force``
    and ``tilt_force`` (n,) [N] (push positive, as
    :func:`wheelloader.bucket.trajectory.cylinder_history`): means over the repeats;
    ``lift_force_std`` and ``tilt_force_std`` (n,) [N]: sample standard deviation across the
    repeats (ddof 1; 0 for one file); ``repeats`` [-] the number of files; ``sources`` their
    paths. The per-repeat forces are kept in the private ``_lift_runs`` / ``_tilt_runs``
    (repeats, n) [N] for :meth:`feature_spread`.
    """

    time: np.ndarray
    travel: np.ndarray
    lift_stroke: np.ndarray
    tilt_stroke: np.ndarray
    lift_force: np.ndarray
    tilt_force: np.ndarray
    lift_force_std: np.ndarray
    tilt_force_std: np.ndarray
    repeats: int
    sources: tuple[str, ...]
    _lift_runs: np.ndarray | None = field(default=None, repr=False, compare=False)
    _tilt_runs: np.ndarray | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = np.shape(self.time)
        for name in ("travel", "lift_stroke", "tilt_stroke", "lift_force", "tilt_force",
                     "lift_force_std", "tilt_force_std"):
            if np.shape(getattr(self, name)) != n or len(n) != 1:
                raise InputError(field=name, value=np.shape(getattr(self, name)),
                                 allowed=f"a 1-D array shaped as time {n}")
        if self.repeats < 1:
            raise InputError(field="repeats", value=self.repeats, allowed="must be >= 1")
        for name in ("_lift_runs", "_tilt_runs"):
            runs = getattr(self, name)
            if runs is not None and np.shape(runs) != (self.repeats, n[0]):
                raise InputError(field=name, value=np.shape(runs),
                                 allowed=f"shape (repeats, n) = {(self.repeats, n[0])}")

    def trajectory(self) -> Trajectory:
        """The mean travel and strokes [m] over ``time`` [s] as the
        :class:`~wheelloader.shovel.path.Trajectory` that drives the DEM bucket."""
        if self.repeats == 1:
            source = self.sources[0]
        else:
            source = f"mean of {self.repeats} repeats: " + ", ".join(self.sources)
        return Trajectory(self.time, self.travel, self.lift_stroke, self.tilt_stroke, source=source)

    def features(self, window: float = 0.1) -> dict[str, float]:
        """:func:`curve_features` of the mean force curves (moving average over ``window`` [s]);
        peaks and means [N], peak times [s], rises [N/s]."""
        return curve_features(self.time, self.lift_force, self.tilt_force, window)

    def feature_spread(self, window: float = 0.1) -> dict[str, float]:
        """Sample standard deviation (ddof 1) across the repeats of each feature of
        :func:`curve_features` (units as the features: N, s, N/s); 0 for one repeat."""
        if self.repeats == 1:
            return dict.fromkeys(FEATURES, 0.0)
        if self._lift_runs is None or self._tilt_runs is None:
            raise InputError(field="repeats", value=self.repeats,
                             allowed="feature_spread needs the per-repeat forces (read_curves keeps them)")
        per_run = [curve_features(self.time, fl, ft, window)
                   for fl, ft in zip(self._lift_runs, self._tilt_runs, strict=True)]
        return {k: float(np.std([f[k] for f in per_run], ddof=1)) for k in FEATURES}


# ----- reading ----------------------------------------------------------------------------------
def read_curves(paths: Sequence[str | Path] | str | Path, machine: Any | None = None) -> MeasuredCurves:
    """Read the repeats of one measured test (CSV format in the module doc) and average them.

    ``paths``: one CSV per repeat; the files must share the time grid (same number of rows,
    times from each file's first row within :data:`TIME_TOLERANCE` = 1e-6 s). ``machine``
    (a :class:`~wheelloader.bucket.machine.Machine`, e.g. ``load_class("5t")``) is needed for
    pressure columns (its circuit areas [m^2]) and, when given, bounds the strokes [m] by
    ``machine.linkage.stroke_limits``. Returns :class:`MeasuredCurves` (s, m, N). Bad input
    raises one InputError naming the file, row and column.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    files = [Path(p) for p in paths]
    seen: set[Path] = set()
    for f in files:
        if f.resolve() in seen:
            raise InputError(field="--measured", value=str(f),
                             allowed="each repeat's file once (given twice, its curve would count double)")
        seen.add(f.resolve())
    if not files:
        raise InputError(field="paths", value=[], allowed="one CSV file per repeat of the test, at least one")
    runs = [_read_one(p, machine) for p in files]
    ref, ref_src = runs[0], str(files[0])
    for path, run in zip(files[1:], runs[1:], strict=True):
        _check_same_grid(ref_src, ref["time"], str(path), run["time"])
    stack = {k: np.stack([r[k] for r in runs]) for k in ref}
    std = {k: (np.std(stack[k], axis=0, ddof=1) if len(runs) > 1 else np.zeros(len(ref["time"])))
           for k in ("lift_force", "tilt_force")}
    return MeasuredCurves(
        time=ref["time"].copy(),
        travel=stack["travel"].mean(axis=0),
        lift_stroke=stack["lift_stroke"].mean(axis=0),
        tilt_stroke=stack["tilt_stroke"].mean(axis=0),
        lift_force=stack["lift_force"].mean(axis=0),
        tilt_force=stack["tilt_force"].mean(axis=0),
        lift_force_std=std["lift_force"],
        tilt_force_std=std["tilt_force"],
        repeats=len(runs),
        sources=tuple(str(p) for p in files),
        _lift_runs=stack["lift_force"],
        _tilt_runs=stack["tilt_force"],
    )


def _check_same_grid(src_a: str, t_a: np.ndarray, src_b: str, t_b: np.ndarray) -> None:
    """Raise InputError naming both files, the first differing row and the values."""
    n = min(len(t_a), len(t_b))
    bad = np.nonzero(np.abs(t_a[:n] - t_b[:n]) > TIME_TOLERANCE)[0]
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"{src_b}, row {i + 1}: time_s = {t_b[i]:.9g} s but {src_a} has time_s = {t_a[i]:.9g} s "
            f"in that row (times from each file's first row); repeats of one test must share the "
            f"time grid within {TIME_TOLERANCE:g} s",
            field="time_s", value=float(t_b[i]), source=src_b, row=i + 1)
    if len(t_a) != len(t_b):
        raise InputError(
            f"{src_b}, row {n + 1}: {src_b} has {len(t_b)} data rows but {src_a} has {len(t_a)}; "
            f"repeats of one test must share the time grid (same rows, times within "
            f"{TIME_TOLERANCE:g} s)",
            field="time_s", value=len(t_b), source=src_b, row=n + 1)


def _read_table(path: Path) -> tuple[dict[str, np.ndarray], list[str]]:
    """read_csv of one curve file (a UTF-8 byte-order mark stripped) and its header names."""
    data = read_csv(path, _COLUMNS, increasing="time_s")
    return {k: np.asarray(v, dtype=float) for k, v in data.items()}, csv_header(path)


def _given(data: dict[str, np.ndarray], header: list[str], name: str) -> bool:
    """A column is given when the header names it and at least one row fills it."""
    return name in header and bool(np.any(np.isfinite(data[name])))


def _every_row(data: dict[str, np.ndarray], name: str, src: str, why: str) -> np.ndarray:
    values = data[name]
    empty = np.nonzero(~np.isfinite(values))[0]
    if empty.size:
        raise InputError(field=name, value="", source=src, row=int(empty[0]) + 1,
                         allowed=f"a value in every row ({why})")
    return values


def _read_one(path: Path, machine: Any | None) -> dict[str, np.ndarray]:
    """One repeat: time [s] and travel [m] from 0, strokes [m], circuit forces [N]."""
    src = str(path)
    data, header = _read_table(path)
    present = ", ".join(header)
    n = len(data["time_s"])
    if n < MIN_ROWS:
        raise InputError(f"{src}: has {n} data rows, at least {MIN_ROWS} needed (a curve needs a "
                         f"start, a peak and an end)", field="time_s", value=n, source=src)
    t = data["time_s"]

    has_travel, has_speed = _given(data, header, "travel_m"), _given(data, header, "speed_mps")
    if has_travel and has_speed:
        both = np.nonzero(np.isfinite(data["travel_m"]) & np.isfinite(data["speed_mps"]))[0]
        i = int(both[0]) if both.size else int(np.nonzero(np.isfinite(data["speed_mps"]))[0][0])
        raise InputError(field="travel_m/speed_mps",
                         value=(float(data["travel_m"][i]), float(data["speed_mps"][i])),
                         source=src, row=i + 1,
                         allowed="give travel_m or speed_mps, not both (the integrated speed would "
                                 "contradict the travel)")
    if has_travel:
        travel = _every_row(data, "travel_m", src, "the file gives travel_m")
        travel = travel - travel[0]
    elif has_speed:
        speed = _every_row(data, "speed_mps", src, "the file gives speed_mps")
        # vehicle travel from the speed by the trapezoidal rule, starting at 0
        travel = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    else:
        raise InputError(f"{src}: missing column 'travel_m' or 'speed_mps' (vehicle travel [m] or "
                         f"speed [m/s]; columns present: {present})", field="travel_m/speed_mps",
                         source=src)

    strokes = {"lift": data["lift_stroke_m"], "tilt": data["tilt_stroke_m"]}
    if machine is not None:
        lim = machine.linkage.stroke_limits
        for (cyl, s), smax in zip(strokes.items(), lim, strict=True):
            bad = np.nonzero(s > smax)[0]
            if bad.size:
                i = int(bad[0])
                raise InputError(field=f"{cyl}_stroke_m", value=float(s[i]), source=src, row=i + 1,
                                 allowed=f"within the {getattr(machine, 'name', 'machine')} "
                                         f"{cyl} cylinder's stroke [0, {smax:.4g}] m")

    forces = {}
    for cyl in CYLINDERS:
        f_col, p_col, r_col = f"{cyl}_force_N", f"{cyl}_pressure_Pa", f"{cyl}_rod_pressure_Pa"
        has_f, has_p, has_r = (_given(data, header, c) for c in (f_col, p_col, r_col))
        if has_f and (has_p or has_r):
            other = p_col if has_p else r_col
            raise InputError(f"{src}: the {cyl} cylinder has both {f_col} and {other}; give its force "
                             f"or its pressures, not both", field=f_col, source=src)
        if has_f:
            forces[cyl] = _every_row(data, f_col, src, f"the file gives {f_col}")
            continue
        if not has_p:
            if has_r:
                raise InputError(f"{src}: {r_col} is given without {p_col}; the rod-side pressure "
                                 f"needs the head-side one", field=p_col, source=src)
            raise InputError(f"{src}: missing column '{f_col}' or '{p_col}' (the {cyl} cylinder's "
                             f"force [N] or head-side pressure [Pa]; columns present: {present})",
                             field=f_col, source=src)
        if machine is None:
            raise InputError(f"{src}: {p_col}: pressures need the cylinders' bore areas: give the "
                             f"loader class (machine)", field=p_col, source=src)
        cylinder = getattr(machine.linkage.design, f"{cyl}_cylinder")
        p_head = _every_row(data, p_col, src, f"the file gives {p_col}")
        p_rod = _every_row(data, r_col, src, f"the file gives {r_col}") if has_r else np.zeros(n)
        forces[cyl] = p_head * cylinder.head_area - p_rod * cylinder.annulus_area
    return {"time": t - t[0], "travel": travel, "lift_stroke": strokes["lift"],
            "tilt_stroke": strokes["tilt"], "lift_force": forces["lift"], "tilt_force": forces["tilt"]}


# ----- features and comparisons ------------------------------------------------------------------
def _curve(name: str, time: ArrayLike, values: ArrayLike, min_len: int = 2) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(time, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.ndim != 1 or v.shape != t.shape or t.size < min_len:
        raise InputError(field=name, value=f"shapes {t.shape} and {v.shape}",
                         allowed=f"equal-length 1-D time [s] and value arrays of at least {min_len} samples")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise InputError(field=name, value="non-finite", allowed="finite time [s] and values")
    if np.any(np.diff(t) <= 0):
        i = int(np.nonzero(np.diff(t) <= 0)[0][0]) + 1
        raise InputError(field=f"{name} time", value=float(t[i]), row=i + 1,
                         allowed=f"strictly increasing (previous sample at {t[i - 1]:g} s)")
    return t, v


def _window_samples(t: np.ndarray, window: float, name: str) -> int:
    """Odd number of samples nearest ``window`` / dt (ties rounded up), at most the curve length.

    A moving average counts samples, so it needs a uniform grid: steps within
    :data:`UNIFORM_STEP_TOLERANCE` of their mean, else InputError (use :func:`resample`).
    """
    check_range("window", window, ge=0, unit="s")
    if window == 0:
        return 1
    steps = np.diff(t)
    dt = (t[-1] - t[0]) / (t.size - 1)
    if np.max(np.abs(steps - dt)) > UNIFORM_STEP_TOLERANCE * dt:
        raise InputError(field=f"{name} time", value=f"steps {steps.min():g} to {steps.max():g} s",
                         allowed=f"a uniform grid (steps within {UNIFORM_STEP_TOLERANCE:.0%} of their mean) "
                                 f"for the moving average; resample() the curve first")
    w = max(1, int(math.floor(window / dt + 0.5)))
    if w % 2 == 0:
        w += 1
    longest = t.size if t.size % 2 else t.size - 1
    return min(w, longest)


def _smoothed(name: str, t: np.ndarray, f: np.ndarray, window: float) -> np.ndarray:
    return smooth(f, _window_samples(t, window, name))


def _trapezoid(y: np.ndarray, x: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def curve_features(time: ArrayLike, lift_force: ArrayLike, tilt_force: ArrayLike,
                   window: float = 0.1) -> dict[str, float]:
    """Peak, peak time, time mean and rise of the lift and tilt force curves (see module doc).

    ``time`` (n,) [s], uniform grid (steps within 1 %); ``lift_force``, ``tilt_force`` (n,)
    [N]; ``window`` [s] of the centred moving average (:func:`wheelloader.shovel.measure.smooth`
    over the odd number of samples nearest window/dt; 0: none). Returns the :data:`FEATURES`
    in order: ``<cyl>_peak_N`` [N] (max |smoothed|), ``<cyl>_peak_time_s`` [s] (on the given
    time axis), ``<cyl>_mean_N`` [N] (trapezoidal time mean), ``<cyl>_rise_N_per_s`` [N/s].
    """
    out: dict[str, float] = {}
    for cyl, force in (("lift", lift_force), ("tilt", tilt_force)):
        t, f = _curve(f"{cyl}_force", time, force, min_len=2)
        s = _smoothed(f"{cyl}_force", t, f, window)
        i = int(np.argmax(np.abs(s)))
        duration = t[-1] - t[0]
        out[f"{cyl}_peak_N"] = float(abs(s[i]))
        out[f"{cyl}_peak_time_s"] = float(t[i])
        out[f"{cyl}_mean_N"] = float(_trapezoid(s, t) / duration)
        out[f"{cyl}_rise_N_per_s"] = (0.0 if i == 0 else
                                      float(np.sign(s[i]) * (s[i] - s[0]) / (t[i] - t[0])))
    return {k: out[k] for k in FEATURES}


def resample(time: ArrayLike, values: ArrayLike, grid: ArrayLike) -> np.ndarray:
    """``values`` (n,) given at ``time`` (n,) [s], linearly interpolated onto ``grid`` [s].

    The grid must lie within [time[0], time[-1]] (no extrapolation), else InputError. Units of
    the values are kept (N, m, ...).
    """
    t, v = _curve("values", time, values)
    g = np.asarray(grid, dtype=float)
    if g.ndim != 1 or not np.all(np.isfinite(g)):
        raise InputError(field="grid", value=g.shape, allowed="a finite 1-D array of times [s]")
    tol = 1e-9 * (t[-1] - t[0])
    if g.size and (g.min() < t[0] - tol or g.max() > t[-1] + tol):
        raise InputError(field="grid", value=f"[{g.min():g}, {g.max():g}] s",
                         allowed=f"within the curve's time [{t[0]:g}, {t[-1]:g}] s (no extrapolation)")
    return np.interp(g, t, v)


def curve_rms(time_a: ArrayLike, f_a: ArrayLike, time_b: ArrayLike, f_b: ArrayLike) -> float:
    """RMS difference [N] (units of the curves) of curve b from curve a on their time overlap.

    b is linearly interpolated onto the samples of a that lie in the overlap
    [max(a0, b0), min(a_end, b_end)] [s]; the RMS is the plain mean over those samples.
    InputError if the curves do not overlap.
    """
    ta, fa = _curve("curve a", time_a, f_a)
    tb, fb = _curve("curve b", time_b, f_b)
    lo, hi = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    inside = (ta >= lo) & (ta <= hi)
    if not np.any(inside):
        raise InputError(field="time", value=f"a [{ta[0]:g}, {ta[-1]:g}] s, b [{tb[0]:g}, {tb[-1]:g}] s",
                         allowed="curves whose times overlap on at least one sample of a")
    diff = fa[inside] - np.interp(ta[inside], tb, fb)
    return float(np.sqrt(np.mean(diff ** 2)))


def peak_error(time_a: ArrayLike, f_a: ArrayLike, time_b: ArrayLike, f_b: ArrayLike,
               window: float = 0.1) -> float:
    """Relative error [-] of the peak of curve b against the peak of the reference curve a.

    (P_b - P_a) / P_a with P = max |moving average over ``window`` [s]| of each curve (as
    ``<cyl>_peak_N`` of :func:`curve_features`; forces in N or any common unit); signed (take
    abs() for the magnitude). InputError if curve a is zero throughout.
    """
    peaks = []
    for name, t, f in (("curve a", time_a, f_a), ("curve b", time_b, f_b)):
        tt, ff = _curve(name, t, f)
        peaks.append(float(np.max(np.abs(_smoothed(name, tt, ff, window)))))
    if peaks[0] == 0:
        raise InputError(field="curve a", value=0.0, allowed="a reference curve with a non-zero peak")
    return (peaks[1] - peaks[0]) / peaks[0]
