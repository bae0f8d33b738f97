"""Reporters attached to a running simulation, as OpenMM's ``simulation.reporters`` and
HOOMD-blue's ``sim.operations.writers`` attach theirs.

A reporter has ``due(step, time) -> bool`` and ``write(sim)``; the simulation asks every
attached reporter before and after each piece of the compiled loop and calls ``write``
when it is due. A reporter that knows its schedule gives ``every_steps`` (and/or
``every_time`` [s]) so the compiled loop stops exactly at its next frame. Attach with
``sim.reporters.append(r)`` or ``sim.add_writer(r)``; :class:`~wheelloader.dem.vtk.VTKWriter`
(ParaView frames) and :class:`ProgressReporter` (the console bar of ``sim.run``) are the two
kinds shipped.

References: P. Eastman et al., "OpenMM 7", *PLoS Comput. Biol.* 13 (2017) e1005659;
J. A. Anderson et al., "HOOMD-blue", *Comput. Mater. Sci.* 173 (2020) 109363.
"""

from __future__ import annotations

import time as _wallclock
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from .simulation import Simulation

__all__ = ["Reporter", "ProgressReporter", "write_snapshot"]


@runtime_checkable
class Reporter(Protocol):
    """What the time loop asks of an attached reporter."""

    def due(self, step: int, time: float) -> bool:
        """True if ``write`` should be called at this step / simulated time [s]."""
        ...

    def write(self, sim: Simulation) -> Any:
        """Report the current state of ``sim``."""
        ...


class ProgressReporter:
    """A rich progress bar over ``total_steps`` steps: simulated time [s], steps/s and the
    estimated time left (``start_time``/``end_time`` [s] of the run, ``first_step`` its
    first step number).

    The bar is updated about every ``interval`` seconds of wall time: ``every_steps`` is
    re-estimated from the measured speed after each update (between 50 and 20,000 steps),
    so the compiled loop returns to Python only that often. Use as a context manager, or
    call :meth:`start` / :meth:`stop`.
    """

    def __init__(
        self,
        total_steps: int,
        start_time: float,
        end_time: float,
        first_step: int = 0,
        interval: float = 0.3,
    ) -> None:
        self.total_steps = int(total_steps)
        self.start_time = float(start_time)
        self.end_time = float(end_time)
        self.interval = float(interval)
        self.every_steps = 200
        self._first_step = self._last_step = int(first_step)
        self._t_start = 0.0
        self._t_last = 0.0
        self._bar: Any = None
        self._task: Any = None

    def start(self) -> ProgressReporter:
        """Open the bar (transient: it disappears when stopped)."""
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        self._bar = Progress(
            TextColumn("DEM"),
            BarColumn(),
            TextColumn("t = {task.fields[t]:.4g} / {task.fields[te]:.4g} s"),
            TextColumn("{task.fields[rate]:.3g} steps/s"),
            TimeRemainingColumn(),
            transient=True,
        )
        self._bar.start()
        self._task = self._bar.add_task(
            "run", total=self.total_steps, t=self.start_time, te=self.end_time, rate=0.0
        )
        self._t_start = self._t_last = _wallclock.perf_counter()
        return self

    def stop(self) -> None:
        """Close the bar."""
        if self._bar is not None:
            self._bar.stop()
            self._bar = None

    def __enter__(self) -> ProgressReporter:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def due(self, step: int, time: float) -> bool:
        """True on multiples of ``every_steps`` (where the loop stops for this reporter)."""
        return int(step) % self.every_steps == 0

    def write(self, sim: Simulation) -> None:
        """Move the bar to ``sim``'s step and time; re-aim ``every_steps`` at ``interval``."""
        step = int(sim.step_count)
        now = _wallclock.perf_counter()
        done = step - self._first_step
        elapsed = now - self._t_last
        if elapsed > 0 and step > self._last_step:
            rate = (step - self._last_step) / elapsed
            self.every_steps = int(min(max(50, rate * self.interval), 20000))
        self._last_step, self._t_last = step, now
        if self._bar is not None:
            self._bar.update(
                self._task,
                completed=done,
                t=sim.time,
                rate=done / max(now - self._t_start, 1e-9),
            )


def write_snapshot(sim: Simulation, directory: str | Path, prefix: str = "frame") -> list[str]:
    """Write the current particles and meshes of ``sim`` as VTK files under ``directory``.

    ``<prefix>_particles_<step>.vtu`` holds the sphere centres [m] with radius [m], velocity
    [m/s], angular velocity [rad/s], body id and contact force magnitude [N];
    ``<prefix>_<mesh>_<step>.vtu`` each mesh's triangles in the world frame [m]. Returns the
    paths written.
    """
    from .vtk import write_mesh_vtk, write_particles_vtk

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    sp = sim.spheres
    files = [
        write_particles_vtk(
            str(out / f"{prefix}_particles_{sim.step_count:08d}"),
            sp.positions,
            sp.radii,
            {
                "radius": sp.radii,
                "velocity": sp.velocities,
                "angular_velocity": sp.angular_velocities,
                "body": sp.body.astype(np.float64),
                "contact_force_magnitude": sp.contact_force_magnitude,
            },
        )
    ]
    for mesh in sim.meshes:
        tris = mesh.triangles_world(sim.time)
        verts = tris.reshape(-1, 3)
        faces = np.arange(verts.shape[0], dtype=np.int64).reshape(-1, 3)
        files.append(write_mesh_vtk(str(out / f"{prefix}_{mesh.name}_{sim.step_count:08d}"), verts, faces))
    return files
