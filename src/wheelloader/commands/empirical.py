"""`wheelloader empirical ...`: the paper's Eq. (1)-(3) from the command line (kN at this edge)."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import InputError
from ._common import print_json, print_table

app = typer.Typer(no_args_is_help=True, help="Empirical shovel-force formula F = 9.8 K L^1.25 B (kN).")


@app.command()
def fit(
    measurements: Path = typer.Argument(
        ..., help="CSV: loader, shovel_force_kN, bucket_width_m, bucket_depth_m[, insertion_depth_m]."
    ),
    k: float | None = typer.Option(
        None, "--k", help="Fix the bucket-depth coefficient k instead of fitting it."
    ),
    k_decimals: int | None = typer.Option(
        None, "--k-decimals", help="Round k before fitting K (the paper rounds to 3 decimals)."
    ),
    weighting: str = typer.Option("relative", help="Least-squares weighting: relative or absolute."),
    plot: Path | None = typer.Option(None, "--plot", help="Write the measured-vs-calculated PNG here."),
    json_out: bool = typer.Option(False, "--json", help="Print machine-readable JSON."),
) -> None:
    """Fit k and K to measured loaders and show measured vs calculated force per loader."""
    from ..empirical import calibrate, plot_calibration, read_measurements
    from ..outputs import check_output_file

    if plot is not None:
        check_output_file(plot, "--plot", ".png")
    if k_decimals is not None and not 0 <= k_decimals <= 12:
        raise InputError(field="--k-decimals", value=k_decimals, allowed="0 to 12 (decimals of k)")
    result = calibrate(read_measurements(measurements), k=k, k_decimals=k_decimals,
                       weighting=weighting)  # type: ignore[arg-type]
    if plot is not None:
        plot_calibration(result, plot)
    if json_out:
        print_json(result.to_dict())
        return
    print_table(
        f"k = {result.model.k:.4f} ({result.k_source}), K = {result.model.K:.4f}",
        ["loader", "measured kN", "calculated kN", "error %"],
        [(r.loader, r.measured / 1e3, r.calculated / 1e3, f"{r.error_pct:+.2f}") for r in result.rows],
    )


@app.command()
def predict(
    K: float = typer.Option(..., "--K", help="K = K1 K2 K3 K4 (dimensionless)."),
    k: float = typer.Option(..., "--k", help="Bucket-depth coefficient k (L = k L1)."),
    bucket_width: float = typer.Option(..., "--bucket-width", help="Bucket width B [m]."),
    bucket_depth: float = typer.Option(..., "--bucket-depth", help="Bucket depth L1 [m]."),
    json_out: bool = typer.Option(False, "--json", help="Print machine-readable JSON."),
) -> None:
    """Predict the shovel force of a bucket from k and K."""
    from ..empirical import EmpiricalModel

    model = EmpiricalModel(k=k, K=K)
    force = model.predict(bucket_width, bucket_depth)
    data = {
        "k": k,
        "K": K,
        "bucket_width_m": bucket_width,
        "bucket_depth_m": bucket_depth,
        "insertion_depth_m": model.insertion_depth(bucket_depth),
        "shovel_force_kN": force / 1e3,
    }
    if json_out:
        print_json(data)
    else:
        print_table("Empirical shovel force", ["quantity", "value"], list(data.items()))
