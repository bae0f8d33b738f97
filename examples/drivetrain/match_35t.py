"""Match the 35 t EWL's wheel motors and print the paper's Table 3 form (Python API example).

Usage: python examples/drivetrain/match_35t.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from wheelloader.drivetrain import (
    ShovelForce,
    accelerate,
    load_vehicle,
    match_power,
    shovel,
    simulate,
)
from wheelloader.drivetrain.plots import plot_run, plot_traction


def main(out: Path) -> None:
    vehicle = load_vehicle("35t")
    force = ShovelForce.from_csv(Path(__file__).with_name("shovel_force_distance.csv"))

    # one scenario with the bundled (initial) motors, as a DataFrame
    df = simulate(vehicle, accelerate(vehicle, "full"), "load")
    print(f"full-load acceleration: front torque share {df.attrs['summary'].front_torque_share:.3f}")
    plot_run(df, out / "example_accelerate_full.png")
    sh = simulate(vehicle, shovel(vehicle, force), "equal", dt=0.02)
    plot_traction(sh, out / "example_shovel_equal.png")
    print(f"shovel, equal split: max slip rear {sh.attrs['summary'].shovel_max_slip_rear:.2f}, "
          f"stalled {sh.attrs['summary'].stalled}")

    # power matching and the Table 3 form
    result = match_power(vehicle, shovel_force=force)
    for cond, row in result.table3.items():
        print(f"{cond:9s}: total {row['total_W'] / 1e3:6.1f} kW, each front motor "
              f"{row['front_motor_W']['left'] / 1e3:6.1f} kW, "
              f"each rear motor {row['rear_motor_W']['left'] / 1e3:6.1f} kW")
    print("paper:     no load 456 / 114 / 114 kW, full load 576 / 213 / 71 kW")
    print("ratings:", result.ratings)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/power"))
