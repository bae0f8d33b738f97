"""The project report: one self-contained HTML file, its figures (PNG), tables (CSV) and JSON.

:func:`write_report` takes the stage results of a project run (SI, as the stages store them)
and renders them: figures by :mod:`.figures`, tables converted to the report's units (kN, kW,
MPa, degrees), the page by a Jinja2 template shipped with the package
(``report/templates/project.html.j2``) with every figure embedded as a base64 PNG, so the file
opens anywhere without a network. ``report.json`` beside it holds every number: the inputs,
every stage result, the tables and each figure's caption and uncertainty. Nothing is
computed here that a stage did not compute; the conversions are units only.
"""

from __future__ import annotations

import base64
import csv
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..results import to_jsonable
from . import figures as fg
from .figures import fnum

__all__ = ["write_report", "render_html", "report_data", "TEMPLATE"]

TEMPLATE = "project.html.j2"
#: the DEM's run-to-run scatter of a pass's peak shovel force (two coupling-interval pairs of the
#: 35 t pass: 1.5 % and 2.5 %; docs/validation-shovel.md), drawn as the table's error bar
DEM_PEAK_SCATTER = 0.025


class _Report:
    """Collects sections, tables and figures while the data is read."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.sections: list[dict[str, Any]] = []
        self.tables: dict[str, dict[str, Any]] = {}
        self.figures: dict[str, dict[str, Any]] = {}

    def section(self, sid: str, title: str, text: str = "") -> dict[str, Any]:
        sec = {"id": sid, "title": title, "text": text, "items": []}
        self.sections.append(sec)
        return sec

    def table(
        self,
        sec: dict[str, Any],
        tid: str,
        caption: str,
        columns: Sequence[str],
        rows: Sequence[Sequence[Any]],
    ) -> None:
        rows = [list(r) for r in rows]
        path = self.out / "tables" / f"{tid}.csv"
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(columns)
            w.writerows(rows)
        entry = {
            "id": tid,
            "caption": caption,
            "columns": list(columns),
            "rows": rows,
            "csv": str(path.relative_to(self.out)),
        }
        self.tables[tid] = entry
        sec["items"].append({"kind": "table", **entry})

    def figure(self, sec: dict[str, Any], fid: str, caption: str, uncertainty: str, path: Path) -> None:
        data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
        entry = {
            "id": fid,
            "caption": caption,
            "uncertainty": uncertainty,
            "png": str(Path(path).relative_to(self.out)),
        }
        self.figures[fid] = entry
        sec["items"].append({"kind": "figure", **entry, "b64": data})

    def note(self, sec: dict[str, Any], text: str) -> None:
        sec["items"].append({"kind": "note", "text": text})


def _kn(v: Any) -> float:
    return fnum(v) / 1e3


def _inputs(rep: _Report, lp: Any) -> None:
    p = lp.project
    sec = rep.section("inputs", "Inputs", f"Project file {lp.path}.")
    m = p.material
    rows = [
        ("material file", m.file, ""),
        ("material", lp.material.name, ""),
        ("measured angle of repose", m.repose_angle_deg, "deg"),
        ("measured bulk density", "-" if m.bulk_density_kg_m3 is None else m.bulk_density_kg_m3, "kg/m^3"),
        ("measured pedestal angle", "-" if m.pedestal_angle_deg is None else m.pedestal_angle_deg, "deg"),
        (
            "static calibration",
            f"{p.static_calibration.method}, budget {p.static_calibration.budget or 'default'}",
            "",
        ),
        ("classes", ", ".join(p.table.classes), ""),
        ("pile coarse-graining factor s", p.table.scale, "-"),
        ("co-simulation", f"{p.cosimulation.machine_class}: {', '.join(p.cosimulation.strategies)}", ""),
        ("drivetrain", p.drivetrain.vehicle, ""),
        ("computations", ", ".join(c for c in p.run.compute if lp.wants(c)), ""),
        ("seed", p.run.seed, ""),
    ]
    if p.mechanical is not None:
        mech = p.mechanical
        what = (
            f"{len(mech.curves)} measured curve file(s)"
            if mech.curves
            else f"measured shovel force {mech.shovel_force_N / 1e3:.1f} kN"
        )
        rows.append(("mechanical calibration", f"{mech.machine_class}: {what}, {mech.method}", ""))
    rep.table(sec, "inputs", "Project inputs", ["input", "value", "unit"], rows)


def _calibration(rep: _Report, lp: Any, results: Mapping[str, dict]) -> None:
    dens = results.get("density_calibration")
    stat = results.get("static_calibration")
    if not dens and not stat:
        return
    sec = rep.section(
        "calibration",
        "Calibrated material",
        "Static calibration (paper section 5, steps 1 and 3): the particle density from the "
        "bulk density, then restitution, static and rolling friction from the angle of repose.",
    )
    rows = []
    if dens:
        rows.append(
            (
                "bulk density [kg/m^3]",
                fnum(dens["target_bulk_density_kg_m3"]),
                fnum(dens["bulk_density_kg_m3"]),
                "1 %",
                dens["dem_runs"],
            )
        )
    if stat:
        s = stat["summary"]
        rows.append(
            (
                "angle of repose [deg]",
                fnum(s["target_repose_angle_deg"]),
                fnum(s["repose_angle_deg"]),
                f"{fnum(s['tolerance_deg']):g} deg",
                s["dem_runs"],
            )
        )
        if s.get("target_pedestal_angle_deg") not in (None, "nan"):
            rows.append(
                (
                    "pedestal angle [deg]",
                    fnum(s["target_pedestal_angle_deg"]),
                    fnum(s.get("pedestal_angle_deg")),
                    "",
                    "",
                )
            )
    rep.table(
        sec,
        "matches",
        "Repose and density matches",
        ["quantity", "measured", "simulated", "tolerance", "DEM runs"],
        rows,
    )
    if stat:
        s = stat["summary"]
        cset = s.get("consistent_set") or {}
        ranges = cset.get("ranges", {}) if isinstance(cset, Mapping) else {}
        mat_rows = []
        for f in ("restitution", "static_friction", "rolling_friction"):
            lo, hi = (ranges.get(f) or ["nan", "nan"])[:2]
            mat_rows.append((f, fnum(s[f]), fnum(lo), fnum(hi)))
        mat_rows.append(("particle density [kg/m^3]", fnum(s["particle_density_kg_m3"]), math.nan, math.nan))
        rep.table(
            sec,
            "material",
            "Calibrated material and its consistent set (the parameter sets whose "
            "predicted angle is within tolerance)",
            ["factor", "calibrated", "consistent low", "consistent high"],
            mat_rows,
        )
        rep.note(sec, f"Converged: {s['converged']}. {s.get('note', '')}")
        scatter = stat.get("seed_scatter_deg")
        angles = [r.get("repose_angle_deg") for r in stat.get("runs", [])]
        if angles:
            p = fg.calibration_history(
                angles,
                fnum(s["target_repose_angle_deg"]),
                fnum(s["tolerance_deg"]),
                rep.out / "figures" / "calibration_history.png",
                scatter=fnum(scatter) if scatter not in (None, "nan") else None,
            )
            unc = (
                f"Each point is one DEM repose test; its seed-to-seed scatter is {fnum(scatter):g} deg "
                "(the material file's seed_scatter_deg)"
                if scatter not in (None, "nan")
                else "Each point is one DEM repose test; its seed-to-seed scatter was not measured for this "
                "material (the Gaussian process's fitted noise is in the note above)"
            )
            rep.figure(
                sec,
                "calibration_history",
                "Angle of repose of every DEM run against the measured angle",
                unc + ".",
                p,
            )
            p = fg.calibrated_set(
                stat.get("runs", []),
                {f: fnum(s[f]) for f in ("static_friction", "rolling_friction")},
                ranges,
                stat.get("bounds", {}),
                rep.out / "figures" / "consistent_set.png",
            )
            rep.figure(
                sec,
                "consistent_set",
                "DEM runs in the friction plane, the calibrated point and the consistent ranges",
                "One angle of repose does not identify three coefficients: every set inside the "
                "consistent ranges matches the measurement within the tolerance widened by two standard "
                "deviations of the surrogate; the calibrated point is one member of that set.",
                p,
            )
    if dens and dens.get("iterations"):
        p = fg.density_iterations(
            dens["iterations"], fnum(dens["target_bulk_density_kg_m3"]), rep.out / "figures" / "density.png"
        )
        rep.figure(
            sec,
            "density",
            "Bulk density of each DEM bulk-density test of the density calibration",
            "Accepted within 1 % of the measured bulk density; the poured bed's solid fraction "
            "scatters from seed to seed, which the running mean of the iteration averages.",
            p,
        )


def _copy_png(rep: _Report, src: Any, name: str) -> Path | None:
    """A stage's own PNG copied under ``figures/`` (None when it is not there)."""
    if not src or not Path(src).exists():
        return None
    dst = rep.out / "figures" / name
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_bytes(Path(src).read_bytes())
    return dst


def _paper(rep: _Report, results: Mapping[str, dict]) -> None:
    scr, fac = results.get("paper_screening"), results.get("paper_factorial")
    if not scr or not fac:
        return
    s = scr["summary"]
    r = fac["result"]
    sec = rep.section(
        "paper",
        "The paper's calibration sequence on the DEM",
        "Paper section 5, steps 2-3, on real DEM repose tests: the six-factor screening "
        "(0.5x and 1.5x the file's values), the calibration factors taken from its result, "
        f"their {fac['levels']}^{len(fac['factors'])} full factorial and the BP network's "
        "inverse, verified by one DEM run.",
    )
    rows = [
        (f, fnum(s["main_effects"][f]), f in s.get("active", []), f in fac["factors"]) for f in s["ranking"]
    ]
    rep.table(
        sec,
        "screening",
        f"Screening: main effects on the angle of repose [deg] (Lenth margin "
        f"{fnum(s.get('margin_of_error')):.3g} deg); the factors chosen for the factorial",
        ["factor", "main effect [deg]", "active", "chosen"],
        rows,
    )
    rep.note(sec, str(s.get("conclusion", "")))
    files = s.get("files") or {}
    for key, name, caption in (
        ("main_effects_plot", "screening_main_effects.png", "Screening: main effects"),
        ("interaction_plot", "screening_interactions.png", "Screening: two-factor interactions"),
    ):
        dst = _copy_png(rep, files.get(key), name)
        if dst is not None:
            rep.figure(
                sec,
                name.removesuffix(".png"),
                f"{caption} on the angle of repose",
                "Each effect is a difference of means of single DEM runs; effects inside Lenth's "
                "margin of error (95 %) are not told from the seed scatter.",
                dst,
            )
    stat = results.get("static_calibration")
    cols = ["method", "DEM runs", "wall time [s]", *fac["factors"], "angle of repose [deg]", "converged"]
    rows = [
        (
            "paper: screening + factorial + BP",
            int(s.get("runs", 0)) + int(r["dem_runs"]),
            fnum(scr.get("timing", {}).get("wall_s")) + fnum(fac.get("timing", {}).get("wall_s")),
            *[fnum(r["params"].get(f)) for f in fac["factors"]],
            fnum(r["simulated"].get("repose_angle_deg")),
            r["converged"],
        )
    ]
    if stat:
        b = stat["summary"]
        rows.append(
            (
                f"{b['method']} (this project's calibration)",
                int(b["dem_runs"]),
                fnum(stat.get("timing", {}).get("wall_s")),
                *[fnum(b.get(f)) for f in fac["factors"]],
                fnum(b["repose_angle_deg"]),
                b["converged"],
            )
        )
    rep.table(
        sec,
        "paper_vs_bayes",
        "The paper's sequence beside this project's calibration: result and cost",
        cols,
        rows,
    )
    rep.note(sec, str(r.get("note", "")))


def _mechanical(rep: _Report, results: Mapping[str, dict]) -> None:
    mech = results.get("mechanical_calibration")
    if not mech:
        return
    s = mech["summary"]
    sec = rep.section(
        "mechanical",
        "Mechanical calibration",
        f"The particle-bucket interaction fitted on the {s['machine']} bucket ({s['method']}, "
        f"{s['dem_runs']} DEM passes; paper section 5, steps 4-5).",
    )
    rows = [(f, fnum(s["params"][f])) for f in s["factors"]]
    rep.table(sec, "mechanical_params", "Calibrated particle-bucket factors", ["factor", "value"], rows)
    rows = [
        (k, _kn(v), _kn(s["simulated"].get(k)), _kn(s["tolerances"].get(k))) for k, v in s["targets"].items()
    ]
    rep.table(
        sec,
        "mechanical_match",
        "Measured targets against the calibrated DEM run [kN]",
        ["target", "measured", "simulated", "tolerance"],
        rows,
    )
    match_png = (s.get("files") or {}).get("match_plot")
    if match_png and Path(match_png).exists():
        dst = rep.out / "figures" / "mechanical_match.png"
        dst.parent.mkdir(parents=True, exist_ok=True)
        dst.write_bytes(Path(match_png).read_bytes())
        rep.figure(
            sec,
            "mechanical_match",
            "Cylinder forces of the calibrated DEM run against the measurement",
            "The targets' tolerance is max(2 s / sqrt(n), 2 %) of each feature (s the spread across "
            "the n measured repeats) or 3 % of a measured peak force.",
            dst,
        )


def _table(rep: _Report, results: Mapping[str, dict]) -> None:
    tab = results.get("shovel_table")
    if not tab:
        return
    from ..shovel.simulate import SLICE_NOTE

    t = tab["table"]
    sec = rep.section(
        "table",
        "Shovel force by class",
        f"The standard S1 pass of each class in its default pile (coarse-graining factor "
        f"s = {fnum(t['scale']):g}) beside the empirical formula, Eq. 1 (F = 9.8 K L^1.25 B) with "
        f"the paper's K = 4.7318, k = 1.013, and refitted (K = {fnum(t['refit_K']):.4g}, "
        f"k = {fnum(t['refit_k']):.4g}: {t['refit_source']}).",
    )
    rows = []
    for r in tab["frame"]:
        rows.append(
            (
                r["class"],
                fnum(r["bucket_width_m"]),
                fnum(r["insertion_depth_m"]),
                _kn(r["dem_force_N"]),
                _kn(r["empirical_paper_K_N"]),
                _kn(r["empirical_refit_N"]),
                _kn(r["analytic_N"]),
                _kn(r["measured_N"]),
                100 * fnum(r["dem_error"]),
                100 * fnum(r["empirical_paper_K_error"]),
                fnum(r["payload_kg"]) / 1e3,
                int(fnum(r["particles"]) or 0),
            )
        )
    rep.table(
        sec,
        "shovel_table",
        "Peak shovel force [kN] by class; errors against the measured value [%]",
        [
            "class",
            "B [m]",
            "L [m]",
            "DEM [kN]",
            "Eq. 1 paper K [kN]",
            "Eq. 1 refit [kN]",
            "analytic [kN]",
            "measured [kN]",
            "DEM error [%]",
            "Eq. 1 error [%]",
            "payload [t]",
            "particles",
        ],
        rows,
    )
    for note in t.get("notes", []):
        rep.note(sec, note)
    p = fg.force_by_class(tab["frame"], rep.out / "figures" / "force_by_class.png", DEM_PEAK_SCATTER)
    rep.figure(
        sec,
        "force_by_class",
        "Peak shovel force by class: DEM, Eq. 1, the analytic model, measured",
        f"DEM error bars: the run-to-run scatter of a pass's peak force, about {DEM_PEAK_SCATTER:.1%} "
        f"(docs/validation-shovel.md). Bias of the model, not in the bars: {SLICE_NOTE}. Eq. 1 misses "
        "large loaders by up to about 30 % (paper, section 1).",
        p,
    )
    if tab.get("curves"):
        p = fg.force_curves(tab["curves"], rep.out / "figures" / "force_curves.png")
        rep.figure(
            sec,
            "force_curves",
            "Shovel force and lift/tilt cylinder forces against time of each class's DEM pass",
            "Forces averaged over 0.1 s (the sensor window); the peak scatters by about "
            f"{DEM_PEAK_SCATTER:.1%} from run to run; slice-mode bias as above.",
            p,
        )


def _cosim(rep: _Report, results: Mapping[str, dict]) -> None:
    co = results.get("cosimulation")
    if not co:
        return
    s = co["summary"]
    h_ms = 1e3 * fnum(s.get("interval_s"))
    sec = rep.section(
        "cosim",
        "Co-simulation",
        f"The {co['class']} loader's traction drives its bucket into the DEM pile, the pile "
        f"pushes back; forces exchanged every {h_ms:.1f} ms.",
    )
    rows = []
    for name, r in s["strategies"].items():
        rows.append(
            (
                name,
                _kn(r["peak_shovel_force_N"]),
                fnum(r["insertion_reached_m"]),
                fnum(r["min_insertion_speed_m_s"]),
                fnum(r["insertion_slip_energy_J"]) / 1e3,
                fnum(r["max_slip_front"]),
                fnum(r["max_slip_rear"]),
                _kn(r["peak_front_motor_power_W"]),
                _kn(r["peak_rear_motor_power_W"]),
                _kn(r.get("peak_pump_power_W")),
                fnum(r.get("payload_kg")) / 1e3,
                fnum(r.get("fill_factor")),
            )
        )
    rep.table(
        sec,
        "cosim",
        "The coupled pass per torque strategy",
        [
            "strategy",
            "peak force [kN]",
            "insertion [m]",
            "min speed [m/s]",
            "slip energy [kJ]",
            "max slip front",
            "max slip rear",
            "front motors peak [kW]",
            "rear motors peak [kW]",
            "pump motor peak [kW]",
            "payload [t]",
            "fill factor",
        ],
        rows,
    )
    p = fg.cosim_panels(co["series"], rep.out / "figures" / "cosim.png")
    rep.figure(
        sec,
        "cosim",
        "Speed, wheel slip, axle motor power and pump motor power against time",
        "Halving the coupling interval changes the slip energy and the payload by well under 2 % and "
        f"moves the peak force within the DEM's run-to-run scatter ({DEM_PEAK_SCATTER:.1%}; "
        "wheelloader.shovel.cosim); the traction curve is the bundled ground's.",
        p,
    )
    first = next(iter(co["series"].values()))
    if "pass" in first:
        p = fg.pressure_curves(
            first["pass"], f"{co['class']}, {next(iter(co['series']))}", rep.out / "figures" / "pressures.png"
        )
        rep.figure(
            sec,
            "pressures",
            "Shovel force against insertion depth, lift and tilt cylinder pressures "
            "against time (the coupled pass)",
            "Pressures are the cylinder forces of the linkage statics over the circuit areas: the same "
            f"relative scatter as the forces, about {DEM_PEAK_SCATTER:.1%} at the peak.",
            p,
        )
    snap = rep.out / co["snapshot_png"] if co.get("snapshot_png") else None
    if snap and Path(snap).exists():
        dst = rep.out / "figures" / "snapshot.png"
        dst.parent.mkdir(parents=True, exist_ok=True)
        dst.write_bytes(Path(snap).read_bytes())
        rep.figure(
            sec,
            "snapshot",
            f"The {co['class']} bucket in the pile at the end of the coupled pass "
            "(particles coloured by their position across the slice)",
            "Qualitative: coarse-grained particles in a periodic slice of the pile.",
            dst,
        )


def _power(rep: _Report, results: Mapping[str, dict]) -> None:
    pw = results.get("power_matching")
    if not pw:
        return
    m = pw["match"]
    t3, paper = m["table3"], m["paper_table3"]
    sec = rep.section(
        "power",
        "Power matching (Table 3)",
        f"The four wheel motors sized and simulated against {pw['force_source']} (paper section 6).",
    )

    def motors(row: Mapping[str, Any], key: str) -> float:
        v = row[key]
        return max(fnum(v["left"]), fnum(v["right"])) if isinstance(v, Mapping) else fnum(v)

    rows = []
    ours: dict[str, float] = {}
    ref: dict[str, float] = {}
    for cond in ("no_load", "full_load"):
        total, front, rear = (
            fnum(t3[cond]["total_W"]),
            motors(t3[cond], "front_motor_W"),
            motors(t3[cond], "rear_motor_W"),
        )
        p = paper[cond]
        rows.append(
            (
                cond.replace("_", " ") + " 4WD acceleration",
                total / 1e3,
                fnum(p["total_W"]) / 1e3,
                front / 1e3,
                fnum(p["front_motor_W"]) / 1e3,
                rear / 1e3,
                fnum(p["rear_motor_W"]) / 1e3,
            )
        )
        label = cond.replace("_", " ")
        ours.update({f"{label} total": total, f"{label} front": front, f"{label} rear": rear})
        ref.update(
            {
                f"{label} total": fnum(p["total_W"]),
                f"{label} front": fnum(p["front_motor_W"]),
                f"{label} rear": fnum(p["rear_motor_W"]),
            }
        )
    rep.table(
        sec,
        "table3",
        "Table 3: peak motor powers [kW], this project beside the paper",
        [
            "condition",
            "total [kW]",
            "paper total [kW]",
            "each front motor [kW]",
            "paper front [kW]",
            "each rear motor [kW]",
            "paper rear [kW]",
        ],
        rows,
    )
    r = m["ratings"]
    rep.table(
        sec,
        "ratings",
        "Matched motor ratings",
        ["motor", "peak torque [N m]", "rated power [kW]"],
        [
            ("front", fnum(r["front_motor"]["peak_torque_Nm"]), _kn(r["front_motor"]["rated_power_W"])),
            ("rear", fnum(r["rear_motor"]["peak_torque_Nm"]), _kn(r["rear_motor"]["rated_power_W"])),
        ],
    )
    p = fg.table3_bars(ours, ref, rep.out / "figures" / "table3.png")
    rep.figure(
        sec,
        "table3",
        "Table 3: peak motor powers of the matched machine beside the paper's",
        "Simulated on the matched machine (energy balance closed to "
        f"{abs(fnum(t3['full_load'].get('energy_balance_error'))):.1e}); the paper's prototype measured "
        "within 2 % of its matched values (its section 6), the only figure for how far such a "
        "simulation is from a machine.",
        p,
    )


def _stages(rep: _Report, outcomes: Mapping[str, Mapping[str, Any]]) -> None:
    sec = rep.section("run", "How this report was made")
    rows = [(o["title"], o["status"], o["key"], fnum(o["wall_s"])) for o in outcomes.values()]
    rep.table(
        sec,
        "stages",
        "Stages: computed now, or reused from the stored result under the same key",
        ["stage", "status", "key", "wall time [s]"],
        rows,
    )


def report_data(
    lp: Any, results: Mapping[str, dict], outcomes: Mapping[str, Mapping[str, Any]], out: Path
) -> tuple[_Report, dict[str, Any]]:
    """Build every figure and table under ``out``; returns the collected report and its JSON."""
    rep = _Report(out)
    _inputs(rep, lp)
    _calibration(rep, lp, results)
    _paper(rep, results)
    _mechanical(rep, results)
    _table(rep, results)
    _cosim(rep, results)
    _power(rep, results)
    _stages(rep, outcomes)
    uncertainty = [(f["caption"], f["uncertainty"]) for f in rep.figures.values()]
    sec = rep.section("uncertainty", "What each figure's uncertainty is")
    rep.table(sec, "uncertainty", "Uncertainty of each figure", ["figure", "uncertainty"], uncertainty)
    data = {
        "project": {
            "name": lp.project.name,
            "file": str(lp.path),
            "inputs": lp.project.model_dump(mode="json", by_alias=True),
        },
        "stages": dict(outcomes),
        "tables": {k: {kk: vv for kk, vv in v.items()} for k, v in rep.tables.items()},
        "figures": rep.figures,
        "results": dict(results),
    }
    return rep, data


def render_html(title: str, sections: Sequence[Mapping[str, Any]]) -> str:
    """The report page from the package's Jinja2 template (autoescaped)."""
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("wheelloader.report", "templates"),
        autoescape=jinja2.select_autoescape(["html", "j2"]),
        undefined=jinja2.StrictUndefined,
    )

    def cell(v: Any) -> str:
        if isinstance(v, bool):
            return str(v)
        if isinstance(v, float):
            return "-" if not math.isfinite(v) else f"{v:.4g}"
        return str(v)

    env.filters["cell"] = cell
    from .. import __version__

    return env.get_template(TEMPLATE).render(title=title, sections=sections, version=__version__)


def write_report(
    lp: Any, results: Mapping[str, dict], outcomes: Mapping[str, Mapping[str, Any]], out_dir: str | Path
) -> dict[str, str]:
    """Write ``report.html``, ``report.json``, ``figures/*.png`` and ``tables/*.csv`` under
    ``out_dir``; returns their paths (``html``, ``json``, ``figures``, ``tables``)."""
    out = Path(out_dir)
    rep, data = report_data(lp, results, outcomes, out)
    html = render_html(lp.project.name, rep.sections)
    tmp = out / "report.html.part"
    tmp.write_text(html, encoding="utf-8")
    tmp.replace(out / "report.html")
    tmp = out / "report.json.part"
    tmp.write_text(json.dumps(_json_safe(to_jsonable(data)), indent=1, allow_nan=False), encoding="utf-8")
    tmp.replace(out / "report.json")
    return {
        "html": str(out / "report.html"),
        "json": str(out / "report.json"),
        "figures": str(out / "figures"),
        "tables": str(out / "tables"),
    }


def _json_safe(obj: Any) -> Any:
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, Mapping):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    return obj
