"""``wheelloader power``: electric drivetrain scenarios and power matching."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import InputError
from ..outputs import check_output_dir
from ..validation import check_range
from ._common import print_json, print_table

app = typer.Typer(no_args_is_help=True, help="Electric drivetrain: traction, slip and power matching.")

_VEHICLE = typer.Option("35t", "--vehicle", help="Bundled vehicle name (35t) or a vehicle YAML file.")
_JSON = typer.Option(False, "--json", help="Print machine-readable JSON.")
_PLOT = typer.Option(None, "--plot", help="Directory for PNG plots.")
_DT = typer.Option(0.05, "--dt", help="Output interval [s] (the integrator step limit is 5 dt).")


def _strategy(name: str, front_share: float):
    from ..drivetrain import STRATEGY_NAMES, Strategy

    if name not in STRATEGY_NAMES:
        raise InputError(field="--strategy", value=name, allowed=f"one of {', '.join(STRATEGY_NAMES)}")
    return Strategy(name, front_share=front_share)


def _force(path: Path | None, vehicle, peak_kN: float | None):
    from ..drivetrain import ShovelForce

    force = ShovelForce.from_csv(path) if path is not None else ShovelForce.empirical(vehicle)
    if peak_kN is not None:
        check_range("--peak-force-kN", peak_kN, gt=0, unit="kN")
        force = force.scaled_to_peak(peak_kN * 1e3)
    return force


@app.command()
def accelerate(
    load: str = typer.Option("none", "--load", help="Payload: none or full (rated load in the bucket)."),
    strategy: str = typer.Option("load", "--strategy", help="equal | fixed | load | slip-control."),
    front_share: float = typer.Option(0.5, "--front-share", help="Front-axle torque share for 'fixed'."),
    vehicle: str = _VEHICLE, dt: float = _DT, json_out: bool = _JSON, plot: Path | None = _PLOT,
) -> None:
    """First-gear straight-line acceleration (full throttle 10-42 s, electric braking to a stop by 58 s)."""
    from ..drivetrain import load_vehicle
    from ..drivetrain.reports import run_accelerate

    if load not in ("none", "full"):
        raise InputError(field="--load", value=load, allowed="'none' or 'full'")
    if plot is not None:
        check_output_dir(plot, "--plot")
    veh = load_vehicle(vehicle)
    report, df = run_accelerate(veh, load, _strategy(strategy, front_share), dt=dt)
    if plot is not None:
        from ..drivetrain.plots import plot_run, plot_traction

        report["plots"] = [str(plot_run(df, plot / f"accelerate_{load}.png")),
                           str(plot_traction(df, plot / f"traction_accelerate_{load}.png"))]
    if json_out:
        print_json(report)
        return
    rows = [[k, report["peak_motor_power_kW"][k], report["peak_motor_torque_Nm"][k]]
            for k in report["peak_motor_power_kW"]]
    print_table(f"accelerate, {load} load: front torque share {report['front_torque_share']:.3f}",
                ["motor", "peak power [kW]", "peak torque [N m]"], rows)
    typer.echo(f"max slip front {report['max_slip_front']:.4f}, rear {report['max_slip_rear']:.4f}; "
               f"energy balance error {report['energy_balance_error']:.2e}")


@app.command()
def shovel(
    force: Path | None = typer.Option(None, "--force", help="CSV: distance_m or time_s, force_N "
                                      "(default: empirical Eq. 1 for the bucket)."),
    strategy: str = typer.Option("load", "--strategy",
                                 help="equal | fixed | load | slip-control | all (side by side)."),
    front_share: float = typer.Option(0.7, "--front-share", help="Front-axle torque share for 'fixed'."),
    ground: str | None = typer.Option(None, "--ground", help="gravel | broken_rock | ore_pile (default: "
                                      "the vehicle's)."),
    peak_force_kN: float | None = typer.Option(None, "--peak-force-kN",
                                               help="Rescale the force to this peak."),
    no_fill: bool = typer.Option(False, "--no-fill", help="Ignore the weight of the material scooped."),
    vehicle: str = _VEHICLE, dt: float = typer.Option(0.02, "--dt", help="Output interval [s]."),
    json_out: bool = _JSON, plot: Path | None = _PLOT,
) -> None:
    """Drive into the pile against a shovel-force history; slip per axle, slip energy, stall."""
    from ..drivetrain import load_vehicle, simulate
    from ..drivetrain import shovel as shovel_scenario
    from ..drivetrain.reports import shovel_report

    if plot is not None:
        check_output_dir(plot, "--plot")
    veh = load_vehicle(vehicle)
    history = _force(force, veh, peak_force_kN)
    if strategy == "all":
        from ..drivetrain.reports import strategy_comparison

        table = strategy_comparison(veh, history, fill=not no_fill, front_share=front_share, dt=dt,
                                    ground=ground)
        if json_out:
            print_json(table)
            return
        keys = ["max_slip_front", "max_slip_rear", "slip_energy_J", "stalled", "insertion_time_s"]
        headers = ["strategy", "max slip front", "max slip rear", "slip energy [J]", "stalled",
                   "insertion time [s]"]
        print_table("shovel, strategies side by side", headers,
                    [[name, *[row[k] for k in keys]] for name, row in table.items()])
        return
    scenario = shovel_scenario(veh, history, fill=not no_fill, ground=ground)
    df = simulate(veh, scenario, _strategy(strategy, front_share), dt=dt)
    report = shovel_report(df.attrs["summary"])
    report["strategy"] = df.attrs["strategy"]
    if plot is not None:
        from ..drivetrain.plots import plot_run, plot_traction

        report["plots"] = [str(plot_run(df, plot / "shovel.png")),
                           str(plot_traction(df, plot / "traction_shovel.png"))]
    if json_out:
        print_json(report)
        return
    print_table(f"shovel ({report['strategy']})", ["quantity", "value"],
                [[k, v] for k, v in report.items() if not isinstance(v, (list, dict))])


@app.command()
def cycle(
    force: Path | None = typer.Option(None, "--force", help="Shovel-force CSV (default: empirical)."),
    strategy: str = typer.Option("load", "--strategy", help="equal | fixed | load | slip-control."),
    front_share: float = typer.Option(0.7, "--front-share", help="Front-axle torque share for 'fixed'."),
    vehicle: str = _VEHICLE, dt: float = _DT, json_out: bool = _JSON, plot: Path | None = _PLOT,
) -> None:
    """V-type work cycle S1-S4: cycle time, energy per cycle and per tonne, motor and engine powers."""
    from ..drivetrain import load_vehicle
    from ..drivetrain.reports import cycle_report

    if plot is not None:
        check_output_dir(plot, "--plot")
    veh = load_vehicle(vehicle)
    report, df = cycle_report(veh, _strategy(strategy, front_share), _force(force, veh, None), dt=dt)
    if plot is not None:
        from ..drivetrain.plots import plot_run

        report["plots"] = [str(plot_run(df, plot / "cycle.png", "V-cycle"))]
    if json_out:
        print_json(report)
        return
    rows = [[name, m["peak_W"] / 1e3, m["mean_W"] / 1e3] for name, m in report["motors"].items()]
    rows.append(["engine", report["engine"]["peak_W"] / 1e3, report["engine"]["mean_W"] / 1e3])
    print_table(f"V-cycle: {report['cycle_time_s']:.1f} s, {report['energy_per_cycle_kWh']:.3f} kWh/cycle, "
                f"{report['energy_per_tonne_kWh']:.4f} kWh/t", ["unit", "peak [kW]", "mean [kW]"], rows)


@app.command()
def match(
    peak_force_kN: float | None = typer.Option(None, "--peak-force-kN",
                                               help="Peak shovel force (default: empirical Eq. 1)."),
    force: Path | None = typer.Option(None, "--force", help="Shovel-force CSV to size and verify against."),
    shovel_result: Path | None = typer.Option(
        None, "--shovel-result",
        help="A DEM pass (its timeseries.csv or folder, from `shovel simulate` or `shovel cosim`): size for "
        "its force curve; Table 3 is then stated with the empirical force beside it."),
    allowed_slip: float = typer.Option(0.2, "--allowed-slip",
                                       help="Slip at which traction limits are taken."),
    pareto: bool = typer.Option(False, "--pareto", help="Also sweep the installed-power / slip-loss front."),
    vehicle: str = _VEHICLE, dt: float = _DT, json_out: bool = _JSON, plot: Path | None = _PLOT,
) -> None:
    """Match front and rear motor ratings, ratio and split; Table 3 of the paper in the same form."""
    from ..drivetrain import ShovelForce, load_vehicle
    from ..drivetrain.matching import PAPER_TABLE3, MatchRequirements, match_power
    from ..drivetrain.reports import match_report

    given = [name for name, v in (("--peak-force-kN", peak_force_kN), ("--force", force),
                                  ("--shovel-result", shovel_result)) if v is not None]
    if shovel_result is not None and len(given) > 1:
        raise InputError(field="/".join(given), value="several", allowed="--shovel-result alone")
    if plot is not None:
        check_output_dir(plot, "--plot")
    veh = load_vehicle(vehicle)
    if shovel_result is not None:
        history = ShovelForce.from_shovel_result(shovel_result)
    else:
        scaled = force is not None or peak_force_kN is not None
        history = _force(force, veh, peak_force_kN) if scaled else None
    req = MatchRequirements(allowed_slip=allowed_slip)
    result = match_power(veh, req, dt=dt, pareto=pareto, shovel_force=history)
    report = match_report(result)
    cases = {"dem" if shovel_result is not None else "model": report}
    if shovel_result is not None:
        cases["empirical"] = match_report(match_power(veh, req, dt=dt))
    if plot is not None:
        from ..drivetrain.plots import plot_pareto, plot_run, plot_traction

        files = [plot_run(result.runs["no_load"], plot / "match_no_load.png"),
                 plot_run(result.runs["full_load"], plot / "match_full_load.png"),
                 plot_traction(result.runs["shovel"], plot / "match_traction_shovel.png")]
        if result.pareto:
            files.append(plot_pareto(result.pareto, plot / "pareto.png"))
        report["plots"] = [str(f) for f in files]
    if json_out:
        if shovel_result is None:
            print_json(report)
        else:
            print_json({**cases, "field_test": PAPER_TABLE3["field_test"]})
        return
    rows = [[f"{cond} ({name})", rep[cond]["total_kW"], rep[cond]["front_motor_kW"]["left"],
             rep[cond]["rear_motor_kW"]["left"], rep[cond]["front_torque_share"]]
            for name, rep in cases.items() for cond in ("no_load", "full_load")]
    print_table("Table 3 form (paper: no load 456/114/114 kW, full load 576/213/71 kW; field test "
                "112.7 kW no load, 211.4 / 72.1 kW front / rear full load, ~3,500 N m peak torque)",
                ["condition (shovel force)", "total [kW]", "each front motor [kW]", "each rear motor [kW]",
                 "front share"], rows)
    for name, rep in cases.items():
        r, q = rep["ratings"], rep["requirements"]
        typer.echo(f"{name}: front motor {r['front_motor']['peak_torque_Nm']:.0f} N m / "
                   f"{r['front_motor']['rated_power_W'] / 1e3:.0f} kW, rear motor "
                   f"{r['rear_motor']['peak_torque_Nm']:.0f} N m / "
                   f"{r['rear_motor']['rated_power_W'] / 1e3:.0f} kW, "
                   f"ratio {r['reduction_ratio']:.2f}, shovel front share {r['shovel_front_share']:.3f}")
        if q.get("traction_limited"):
            typer.echo(f"  the tyres transmit at most {q['transmittable_shovel_force_N'] / 1e3:.0f} kN of "
                       f"the {q['requested_shovel_force_N'] / 1e3:.0f} kN asked: the "
                       f"{q['first_slipping_axle']} axle slips first; the motors are sized for the force "
                       "that can be transmitted")
