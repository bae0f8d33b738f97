"""Run a project: its stages in order, each reused when its key is stored, then the report.

Folder layout under ``OUT``::

    report.html          the self-contained report (plots embedded)
    report.json          every number in it
    figures/*.png        the report's figures; tables/*.csv its tables
    run.log              what ran, was reused or recomputed, with times
    stages/<stage>/<key>.json   stage results (checksummed, :mod:`.store`)
    work/<stage>/...     the stages' own files and DEM stores (sweep records, stored passes)
    work/piles/          the pile cache shared by every shoveling stage

A stage's key is the hash of its inputs, of the stable digests of the upstream results it
reads and of the code stamp; a stored result under that key is reused, so a rerun computes
nothing and a changed input reruns only the stages downstream of it. Inside a stage every DEM
run is stored by its own key the moment it ends (:mod:`wheelloader.calibration.sweeps`), so a
run killed mid-sweep and started again redoes only the runs that were in flight.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from ..errors import InputError
from ..outputs import make_output_dir
from ..results import Result
from .schema import LoadedProject, load_project
from .stages import STAGES, Stage, StageContext
from .store import StageStore, stable_digest, stage_key

__all__ = ["ProjectRun", "StageOutcome", "Observer", "check_out_dir", "run_project", "code_stamp"]

log = logging.getLogger("wheelloader.project")


class Observer(Protocol):
    """What the runner tells a progress display (all optional to act on)."""

    def plan(self, stages: list[tuple[str, str]]) -> None: ...
    def started(self, name: str) -> None: ...
    def watch(self, name: str, stores: list[Path], total: int | None, unit: str) -> None: ...
    def finished(self, name: str, status: str, wall_s: float) -> None: ...


class _Silent:
    def plan(self, stages: list[tuple[str, str]]) -> None:
        pass

    def started(self, name: str) -> None:
        pass

    def watch(self, name: str, stores: list[Path], total: int | None, unit: str) -> None:
        pass

    def finished(self, name: str, status: str, wall_s: float) -> None:
        pass


@dataclass(frozen=True)
class StageOutcome(Result):
    """One stage of a run: ``status`` (``computed``, ``reused``, ``recomputed`` after a corrupt
    store, ``skipped``), ``key``, wall time ``wall_s`` [s], where its result is stored."""

    name: str
    title: str
    status: str
    key: str
    wall_s: float
    stored: str


@dataclass(frozen=True)
class ProjectRun(Result):
    """A finished run: the output folder, the stage outcomes, the results by stage (SI), the
    report files and the total wall time [s]."""

    out_dir: Path
    stages: dict[str, StageOutcome]
    results: dict[str, dict] = field(repr=False)
    files: dict[str, str]
    wall_s: float

    _dict_exclude = ("results",)


def code_stamp() -> str:
    """The stamp of the code the stages' numbers depend on (the shoveling code's, which covers
    the DEM engine, the material model and the catalog, plus the package version)."""
    from ..shovel.pile import code_version

    return code_version()


def check_out_dir(path: str | Path) -> Path:
    """``path`` as a writable folder (created); InputError naming ``--out`` if it is a file or
    cannot be created or written."""
    return make_output_dir(path, "--out")


def _attach_log(out_dir: Path) -> logging.Handler:
    handler = logging.FileHandler(out_dir / "run.log", encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    return handler


def run_project(
    project: str | Path | LoadedProject,
    out_dir: str | Path,
    *,
    scheduler: str | None = None,
    observer: Observer | None = None,
    report: bool = True,
    stage_hook: Callable[[str], None] | None = None,
) -> ProjectRun:
    """Run ``project`` (a project file or a :class:`~.schema.LoadedProject`) into ``out_dir``.

    Everything is checked before any DEM run (InputError naming the file and field). Each wanted
    stage is reused when its key is stored and valid, else computed (and stored). ``scheduler``
    a Dask scheduler address for the sweeps (default: local processes); ``observer`` receives
    the progress; ``report`` writes the HTML report, its figures, tables and JSON;
    ``stage_hook`` is called with each stage's name before it starts (tests). Returns a
    :class:`ProjectRun`.
    """
    lp = project if isinstance(project, LoadedProject) else load_project(project)
    if scheduler is not None and not (
        isinstance(scheduler, str) and scheduler.startswith(("tcp://", "tls://", "inproc://"))
    ):
        raise InputError(
            field="--scheduler", value=scheduler, allowed="a Dask address such as tcp://host:8786"
        )
    out = check_out_dir(out_dir)
    obs = observer or _Silent()
    handler = _attach_log(out)
    t0 = time.perf_counter()
    try:
        log.info("project %s (%s) into %s", lp.project.name, lp.path, out)
        store = StageStore(out / "stages")
        code = code_stamp()
        wanted = [s for s in STAGES if s.wanted(lp)]
        obs.plan([(s.name, s.title) for s in wanted])
        results: dict[str, dict] = {}
        outcomes: dict[str, StageOutcome] = {}
        for stage in wanted:
            outcomes[stage.name] = _run_stage(
                stage, lp, out, store, code, results, scheduler, obs, stage_hook
            )
        files: dict[str, str] = {}
        if report:
            from ..report.project import write_report

            t_report = time.perf_counter()
            files = write_report(lp, results, {k: v.to_dict() for k, v in outcomes.items()}, out)
            log.info("report written to %s in %.1f s", files["html"], time.perf_counter() - t_report)
        wall = time.perf_counter() - t0
        log.info("done in %.1f s", wall)
        return ProjectRun(out_dir=out, stages=outcomes, results=results, files=files, wall_s=wall)
    except BaseException as exc:
        log.error("stopped: %s: %s", type(exc).__name__, exc)
        raise
    finally:
        log.removeHandler(handler)
        handler.close()


def _run_stage(
    stage: Stage,
    lp: LoadedProject,
    out: Path,
    store: StageStore,
    code: str,
    results: dict[str, dict],
    scheduler: str | None,
    obs: Observer,
    hook: Callable[[str], None] | None,
) -> StageOutcome:
    upstream = {d: stable_digest(results[d]) for d in stage.depends if d in results}
    inputs = stage.inputs(lp)
    key = stage_key(stage.name, inputs, upstream, code)
    obs.started(stage.name)
    t0 = time.perf_counter()
    stored, state = store.load(stage.name, key)
    if stored is not None:
        results[stage.name] = stored
        wall = time.perf_counter() - t0
        log.info("stage %s: reused (key %s)", stage.name, key)
        obs.finished(stage.name, "reused", wall)
        return StageOutcome(stage.name, stage.title, "reused", key, wall, str(store.path(stage.name, key)))
    if state.startswith("corrupt"):
        log.warning(
            "stage %s: stored result %s is %s; computing it again",
            stage.name,
            store.path(stage.name, key),
            state,
        )
    if hook is not None:
        hook(stage.name)
    ctx = StageContext(
        work=out / "work" / stage.name,
        pile_cache=out / "work" / "piles",
        workers=lp.project.run.workers,
        scheduler=scheduler,
        seed=lp.project.run.seed,
        key=key,
        watch=lambda dirs, total, unit: obs.watch(stage.name, dirs, total, unit),
    )
    ctx.work.mkdir(parents=True, exist_ok=True)
    log.info("stage %s: computing (key %s)", stage.name, key)
    result = stage.run(ctx, lp, {d: results[d] for d in stage.depends if d in results})
    wall = time.perf_counter() - t0
    result = {**result, "timing": {"wall_s": wall}}
    path = store.save(stage.name, key, inputs, result)
    stored, _ = store.load(stage.name, key)  # the stored form (NaN as null), as a rerun sees it
    results[stage.name] = stored if stored is not None else result
    status = "recomputed" if state.startswith("corrupt") else "computed"
    log.info("stage %s: %s in %.1f s", stage.name, status, wall)
    obs.finished(stage.name, status, wall)
    return StageOutcome(stage.name, stage.title, status, key, wall, str(path))
