"""Progress of a project run a person can follow: one live display (rich) of the stages, the
current one with its own bar (DEM runs stored of the stage's budget, elapsed time, ETA).

The bar counts the records in the stage's sweep stores (one file per finished DEM run,
:class:`~wheelloader.calibration.sweeps.ResultStore`), polled twice a second by a thread of
this process, so it works the same for local workers and a Dask cluster. Stages without a
store show a spinner and their elapsed time.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

__all__ = ["LiveDisplay", "count_records"]


def count_records(stores: list[Path]) -> int:
    """Finished DEM runs recorded in the sweep store folders ``stores``."""
    n = 0
    for s in stores:
        rec = Path(s) / "records"
        if rec.is_dir():
            n += sum(1 for _ in rec.glob("*.json"))
    return n


class LiveDisplay:
    """A rich live display implementing :class:`~wheelloader.project.runner.Observer`; use as a
    context manager around :func:`~wheelloader.project.runner.run_project`."""

    def __init__(self, console=None) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            SpinnerColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.console = console or Console(stderr=True)
        self.bar = Progress(
            SpinnerColumn(),
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=self.console,
        )
        self.stages: list[tuple[str, str]] = []
        self.status: dict[str, str] = {}
        self.live = None
        self._task = None
        self._watch: tuple[list[Path], int] | None = None
        self._base = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    # rendering -------------------------------------------------------------
    def _render(self):
        from rich.console import Group
        from rich.table import Table

        table = Table(title="wheelloader run", show_edge=False, expand=False)
        table.add_column("stage")
        table.add_column("status")
        for name, title in self.stages:
            table.add_row(title, self.status.get(name, "waiting"))
        return Group(table, self.bar)

    def __enter__(self) -> LiveDisplay:
        from rich.live import Live

        self.live = Live(self._render(), console=self.console, refresh_per_second=4, transient=False)
        self.live.__enter__()
        self._thread = threading.Thread(target=self._poll, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2)
        if self.live is not None:
            self.live.update(self._render())
            self.live.__exit__(*exc)

    def _poll(self) -> None:
        while not self._stop.wait(0.5):
            with self._lock:
                if self._watch is not None and self._task is not None:
                    stores, _ = self._watch
                    self.bar.update(self._task, completed=max(0, count_records(stores) - self._base))
                if self.live is not None:
                    self.live.update(self._render())

    # observer --------------------------------------------------------------
    def plan(self, stages: list[tuple[str, str]]) -> None:
        self.stages = list(stages)

    def started(self, name: str) -> None:
        with self._lock:
            self.status[name] = "[yellow]running"
            title = dict(self.stages).get(name, name)
            self._task = self.bar.add_task(title, total=None)
            self._watch = None
            self._t0 = time.perf_counter()

    def watch(self, name: str, stores: list[Path], total: int | None, unit: str) -> None:
        with self._lock:
            if self._task is None:
                return
            title = dict(self.stages).get(name, name)
            if stores and total:
                self._base = 0
                done = count_records(stores)
                self.bar.update(
                    self._task, description=f"{title}: {unit}", total=max(total, done), completed=done
                )
                self._watch = (stores, total)
            elif unit:
                self.bar.update(self._task, description=f"{title}: {unit}")

    def finished(self, name: str, status: str, wall_s: float) -> None:
        with self._lock:
            colour = "green" if status in ("computed", "reused", "recomputed") else "red"
            self.status[name] = f"[{colour}]{status}[/] ({wall_s:.1f} s)"
            if self._task is not None:
                self.bar.remove_task(self._task)
            self._task = None
            self._watch = None
            if self.live is not None:
                self.live.update(self._render())
