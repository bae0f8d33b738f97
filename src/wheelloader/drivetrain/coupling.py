"""The loader's longitudinal dynamics advanced one coupling interval at a time.

A co-simulation (:mod:`wheelloader.shovel.cosim`) alternates this model with a pile model (the
DEM or a force law): the pile model advances over one interval with the bucket on a path
predicted from this vehicle's state, and the vehicle then advances over the same interval
against the pile's reaction averaged over it (held: a zero-order hold, as EDEM's couplings to
RecurDyn and Adams pass forces). The equations, the torque strategies, the DC bus and the
energy integrals are those of :func:`wheelloader.drivetrain.dynamics.simulate` (the same
right-hand side); only the pile reaction differs: a held horizontal force [N] (regularised at
standstill, so the pile never pushes the machine back) and a held downward force [N] on the
bucket (the weight of the payload and the pile's vertical reaction), which shifts the axle
loads.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from ..errors import InputError, SimulationError
from .dynamics import _METHOD, _N_DYN, _Consts, _jac_sparsity, _PhaseModel, phase_frame
from .scenarios import Phase
from .strategies import Strategy, make_strategy
from .summary import ENERGY_TERMS, RunSummary, summarize
from .vehicle import Vehicle, axle_loads

__all__ = ["HeldPileReaction", "VehicleStepper"]


class HeldPileReaction:
    """The pile's reaction on the bucket over one coupling interval (the ``shovel`` of a
    :class:`~wheelloader.drivetrain.scenarios.Phase`): ``horizontal`` [N] opposing travel and
    ``downward`` [N] on the bucket, both set by the co-simulation before each interval."""

    target_insertion = None
    duration = None

    def __init__(self) -> None:
        self.horizontal = 0.0
        self.downward = 0.0

    def __call__(self, insertion: float, time: float) -> float:
        return self.horizontal


class _CoupledPhaseModel(_PhaseModel):
    """A phase whose pile reaction is held: the downward force comes from the pile model
    (not the vehicle's fixed vertical fraction) and acts whether or not the machine moves."""

    def __init__(self, *args, reaction: HeldPileReaction, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.reaction = reaction

    def loads(self, fill: float, f_h: float) -> tuple[np.ndarray, np.ndarray]:
        ax = axle_loads(self.vehicle, payload=self.phase.payload + fill, shovel_horizontal=f_h,
                        shovel_vertical=self.reaction.downward, grade=self.grade)
        return np.array([ax.front, ax.front, ax.rear, ax.rear]) * 0.5, self._dn_da


class VehicleStepper:
    """The vehicle of :mod:`wheelloader.drivetrain.dynamics`, advanced interval by interval.

    ``vehicle`` and ``strategy`` (a :class:`~wheelloader.drivetrain.strategies.Strategy` or its
    name); ``initial_speed`` [m/s]; ``ground`` (default: the vehicle's) and ``grade`` [rad];
    ``rtol`` of the stiff integrator (BDF, as the drivetrain runs). Call :meth:`begin` with a
    :class:`~wheelloader.drivetrain.scenarios.Phase` (its ``shovel`` is replaced by
    :attr:`reaction`), then :meth:`advance` per interval. :meth:`frame` gives the time history
    with the columns of :func:`~wheelloader.drivetrain.dynamics.simulate` at every interval's end.
    """

    def __init__(
        self,
        vehicle: Vehicle,
        strategy: Strategy | str = "load",
        *,
        initial_speed: float = 0.0,
        ground: str | None = None,
        grade: float = 0.0,
        rtol: float = 1e-6,
    ) -> None:
        self.vehicle = vehicle
        self.strategy = make_strategy(strategy) if isinstance(strategy, str) else strategy
        self.grade = float(grade)
        self.rtol = float(rtol)
        self.c = _Consts.build(vehicle, vehicle.ground_model(ground))
        self.reaction = HeldPileReaction()
        n = _N_DYN + len(ENERGY_TERMS)
        self.y = np.zeros(n)
        self.y[1] = float(initial_speed)
        self.y[2:6] = float(initial_speed) / self.c.r
        self.time = 0.0
        self._atol = np.concatenate([np.full(_N_DYN, 1e-7), np.full(len(ENERGY_TERMS), 1e-2)])
        self._sparsity = _jac_sparsity(n)
        self._model: _CoupledPhaseModel | None = None
        self._phase_start = 0.0
        self._phase_times: list[float] = []
        self._phase_states: list[np.ndarray] = []
        self._frames: list[pd.DataFrame] = []
        self._phases: list[dict] = []
        self._phase_info: dict = {}
        self._phase_rows = []

    @property
    def position(self) -> float:
        """Vehicle position [m] (0 at the start)."""
        return float(self.y[0])

    @property
    def speed(self) -> float:
        """Vehicle speed [m/s]."""
        return float(self.y[1])

    def max_downward_force(self, keep: float = 0.1) -> float:
        """The largest downward force [N] on the bucket the machine can react at the present
        horizontal reaction while its rear axle keeps ``keep`` of its empty static load, braked
        by that reaction: beyond it the machine tips forward over its front axle, so no larger
        force reaches the bucket (its tipping load)."""
        v = self.vehicle
        f_h = self.reaction.horizontal
        # with the load transfer of the hardest braking: all of f_h decelerating the machine plus
        # the speed controller's own braking (its demand m dv / tau, about 2 m/s^2 from a pass speed)
        braking = -f_h / v.empty_mass - 2.0
        rear0 = axle_loads(v, acceleration=braking, shovel_horizontal=f_h, shovel_vertical=0.0,
                           grade=self.grade).rear
        empty = axle_loads(v, grade=self.grade).rear
        lever = v.shovel_point_ahead_of_front_axle / v.wheelbase  # rear unload per newton down
        return max((rear0 - keep * empty) / lever, 0.0)

    @property
    def acceleration(self) -> float:
        """Vehicle acceleration [m/s^2] at the present state under the held reaction."""
        if self._model is None:
            return 0.0
        return float(self._model.evaluate(self.time - self._phase_start, self.y)[1])

    def begin(self, phase: Phase, *, target_insertion: float | None = None, insertion: bool = False) -> None:
        """Start ``phase`` at the present state (the rows of the phases before are kept).
        ``insertion``: the phase drives the bucket into the pile (the run summary's shovel
        phase), ``target_insertion`` [m] its planned depth."""
        import dataclasses

        self._close_phase()
        phase = dataclasses.replace(phase, shovel=self.reaction, fill_payload=0.0)
        self._model = _CoupledPhaseModel(
            self.c, self.vehicle, phase, self.strategy, self.grade, x0=self.position, v0=self.speed,
            reaction=self.reaction,
        )
        self._model._eta_gen = self.vehicle.generator.efficiency
        self._phase_start = self.time
        self._phase_times = [0.0]
        self._phase_states = [self.y.copy()]
        self._phase_rows: list[dict] = []
        self._phase_info = {"name": phase.name, "start_s": self.time, "terminated": False,
                            "target_insertion_m": target_insertion, "shovel": bool(insertion)}

    def advance(self, duration: float) -> None:
        """Advance by ``duration`` [s] against the held :attr:`reaction`."""
        if self._model is None:
            raise InputError(field="phase", value=None, allowed="call begin(phase) before advance()")
        m = self._model
        t0 = self.time - self._phase_start
        t1 = t0 + float(duration)
        if not self._phase_rows:  # the phase's first row, under the reaction of its first interval
            self._phase_rows.append(m.evaluate(t0, self.y, full=True)[1])
        sol = solve_ivp(
            lambda t, yy: m.evaluate(t, yy), (t0, t1), self.y, method=_METHOD, rtol=self.rtol,
            atol=self._atol, max_step=float(duration), jac_sparsity=self._sparsity,
        )
        if sol.status < 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise SimulationError(
                f"vehicle dynamics failed at t = {self.time:.4g} s ({m.phase.name}): {sol.message}",
                step=len(self._phase_times),
            )
        self.y = sol.y[:, -1].copy()
        self.time += float(duration)
        self._phase_times.append(t1)
        self._phase_states.append(self.y.copy())
        # recorded now: the reaction held over this interval is replaced before the next one
        self._phase_rows.append(m.evaluate(t1, self.y, full=True)[1])

    def _current(self) -> tuple[pd.DataFrame, dict] | None:
        if self._model is None or len(self._phase_times) < 2:
            return None
        t_rel = np.asarray(self._phase_times)
        df = phase_frame(
            self._model, self._phase_start, t_rel, np.column_stack(self._phase_states), self._phase_rows
        )
        ke = df["E_kinetic_J"].to_numpy()
        info = {**self._phase_info, "duration_s": float(t_rel[-1]), "ke_start_J": float(ke[0]),
                "ke_end_J": float(ke[-1])}
        return df, info

    def _close_phase(self) -> None:
        current = self._current()
        if current is not None:
            self._frames.append(current[0])
            self._phases.append(current[1])
        self._model = None

    def frame(self) -> pd.DataFrame:
        """The time history so far (columns of the drivetrain's ``simulate``, one row per interval
        end), ``attrs["summary"]`` its :class:`~wheelloader.drivetrain.summary.RunSummary`."""
        current = self._current()
        frames = self._frames + ([current[0]] if current else [])
        if not frames:
            raise InputError(field="coupled run", value="no interval", allowed="at least one advance()")
        df = pd.concat(frames, ignore_index=True)
        df.attrs["phases"] = self._phases + ([current[1]] if current else [])
        df.attrs["strategy"] = self.strategy.display_name
        df.attrs["summary"] = self.summary(df)
        return df

    def summary(self, df: pd.DataFrame) -> RunSummary:
        """:func:`~wheelloader.drivetrain.summary.summarize` of ``df``."""
        return summarize(df, self.vehicle)
