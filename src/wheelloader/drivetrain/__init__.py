"""Electric drivetrain of a large wheel loader: traction, slip, torque split, power matching.

After section 6 of "Research on Shovel-Force Prediction and Power-Matching Optimization of a
Large-Tonnage Electric Wheel Loader" (Applied Sciences, 2024); traction after Brixius (1987) /
ASABE D497.

Public API: :func:`load_vehicle`, :func:`simulate`, :func:`match_power`, :func:`demo_stage`,
scenario builders :func:`accelerate`, :func:`shovel`, :func:`v_cycle`, :class:`ShovelForce`,
:class:`Strategy`; :class:`VehicleStepper` advances the vehicle one coupling interval at a time
(the co-simulation with the DEM pile, :mod:`wheelloader.shovel.cosim`).
"""
from .components import DieselEngine, Generator, Inverter, PumpMotor, Reducer, TractionMotor
from .coupling import HeldPileReaction, VehicleStepper
from .dynamics import ENERGY_TERMS, WHEELS, energy_balance, simulate, simulate_wheel, summarize
from .scenarios import Phase, Scenario, ShovelForce, accelerate, shovel, v_cycle
from .strategies import STRATEGY_NAMES, Strategy, make_strategy
from .summary import EnergyBalance, RunSummary
from .tyre import Ground, TractionCurve, Tyre, regularised_slip
from .vehicle import GRAVITY, AxleLoads, Vehicle, axle_loads, ground_names, load_ground, load_vehicle

__all__ = [
    "AxleLoads", "DieselEngine", "ENERGY_TERMS", "EnergyBalance", "GRAVITY", "Generator", "Ground",
    "HeldPileReaction", "VehicleStepper",
    "Inverter", "Phase", "PumpMotor", "Reducer", "RunSummary", "STRATEGY_NAMES", "Scenario",
    "ShovelForce", "Strategy", "TractionCurve", "TractionMotor", "Tyre", "Vehicle", "WHEELS",
    "accelerate", "axle_loads", "energy_balance", "ground_names", "load_ground", "load_vehicle",
    "make_strategy", "regularised_slip", "shovel", "simulate", "simulate_wheel", "summarize", "v_cycle",
]


def match_power(*args, **kwargs):
    """Size and verify the wheel motors; see :func:`wheelloader.drivetrain.matching.match_power`."""
    from .matching import match_power as _match_power

    return _match_power(*args, **kwargs)


def demo_stage(out_dir, quick: bool = False, shovel_force_N: float | None = None):
    """Drivetrain demo stage (files under ``out_dir/power/``, the peak shovel force
    ``shovel_force_N`` [N]); returns a :class:`~wheelloader.drivetrain.demo.PowerDemoResult`.
    See :func:`wheelloader.drivetrain.demo.demo_stage`."""
    from .demo import demo_stage as _demo_stage

    return _demo_stage(out_dir, quick=quick, shovel_force_N=shovel_force_N)


__all__ += ["match_power", "demo_stage"]
