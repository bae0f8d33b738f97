"""The same shoveling pass in LIGGGHTS 3.8, the reference open-source DEM engine (MPI-parallel).

:func:`simulate_liggghts` sets the pass up exactly as :func:`wheelloader.shovel.simulate` does
(:func:`~wheelloader.shovel.simulate.prepare_case`: the same pile, bucket mesh, path, time
step and domain), writes it as a LIGGGHTS input (:mod:`wheelloader.shovel.liggghts`), runs it
with ``mpirun -np ranks`` and turns LIGGGHTS' bucket force and torque into the same
:class:`~wheelloader.shovel.ShovelResult` (:func:`~wheelloader.shovel.simulate.assemble`).
It is both the cross-check of our engine on the real job and the path for a pile that
outgrows one machine (LIGGGHTS runs on MPI clusters).

LIGGGHTS-PUBLIC has no rigid multi-sphere clumps, so the pile must be of plain spheres (a
material file with ``particle.shape: sphere``). The payload is read from a particle dump at
the end of the run. Units: SI throughout.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .path import PassSpec, Trajectory, standard_pass
from .simulate import ShovelResult, assemble, prepare_case, start_clearance

__all__ = ["simulate_liggghts", "liggghts_case"]


def liggghts_case(pile: Any, case: Any, *, sensor_every: int = 10) -> Any:
    """The :class:`~wheelloader.shovel.liggghts.LiggghtsCase` of a prepared pass (spheres only)."""
    from .liggghts import LiggghtsCase, cdt_from_edem_standard

    m = pile.material_for_run()
    if m.particle.shape != "sphere":
        raise InputError(
            field="particle.shape",
            value=m.particle.shape,
            allowed="'sphere' for --engine liggghts: LIGGGHTS-PUBLIC 3.8 has no rigid multi-sphere clumps",
        )
    if pile.spec.ground != "steel":
        raise InputError(
            field="pile.ground",
            value=pile.spec.ground,
            allowed="'steel' for --engine liggghts (its ground plane is a steel wall)",
        )
    wall_values = m.model_copy(update={"bucket": None}).bucket_factor_values()
    if m.bucket is not None and m.bucket_factor_values() != wall_values:
        raise InputError(
            field="bucket",
            value=m.bucket.model_dump(),
            allowed="the wall's coefficients for --engine liggghts (its export has one wall type for "
            "the ground, the back wall and the bucket): drop the bucket section or set it equal",
        )
    model = m.interaction.rolling_model
    if model == "edem_standard":
        mu_pp = cdt_from_edem_standard(m.interaction.rolling_friction)
        mu_pw = cdt_from_edem_standard(m.wall.rolling_friction, wall=True)
    elif model == "cdt":
        mu_pp, mu_pw = m.interaction.rolling_friction, m.wall.rolling_friction
    else:
        raise InputError(
            field="interaction.rolling_model",
            value=model,
            allowed="edem_standard or cdt for --engine liggghts (LIGGGHTS' cdt model)",
        )
    p = case.shifted_path()
    objs = m.dem_objects()
    ore, steel = objs["material"], objs["wall_material"]
    return LiggghtsCase(
        positions=pile.positions,
        radii=pile.scales,
        density=m.material.density_kg_m3,
        particle_youngs_modulus=ore.youngs_modulus,
        particle_poisson_ratio=m.material.poisson_ratio,
        wall_youngs_modulus=steel.youngs_modulus,
        wall_poisson_ratio=m.wall.poisson_ratio,
        restitution_pp=m.interaction.restitution,
        restitution_pw=m.wall.restitution,
        friction_pp=m.interaction.static_friction,
        friction_pw=m.wall.static_friction,
        rolling_friction_pp=mu_pp,
        rolling_friction_pw=mu_pw,
        box_lo=case.box_lo,
        box_hi=case.box_hi,
        periodic=(False, case.slice_mode, False),
        ground_z=0.0,
        mesh_vertices=case.vertices,
        mesh_faces=case.faces,
        motion_times=np.concatenate([[0.0], p.time]),
        motion_positions=np.vstack([p.position[:1], p.position]),
        motion_quaternions=np.vstack([p.quaternion[:1], p.quaternion]),
        reference_point=(0.0, 0.0, 0.0),
        dt=case.dt,
        sample_interval=sensor_every * case.dt,
        back_wall_x=pile.back_x,
    )


def _read_dump(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Positions (n,3) [m] and radii (n,) [m] of a LIGGGHTS ``dump custom id x y z radius`` file."""
    lines = path.read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS"))
    data = np.array([ln.split() for ln in lines[k + 1 :] if ln.strip()], dtype=float).reshape(-1, 5)
    return data[:, 1:4], data[:, 4]


def simulate_liggghts(
    machine: Any,
    pile: Any,
    trajectory: Trajectory | None = None,
    *,
    pass_spec: PassSpec | None = None,
    work_dir: str | Path,
    ranks: int = 2,
    window: float = 0.1,
    relax_time: float = 0.05,
    sensor_every: int = 10,
    liggghts: str = "liggghts",
) -> ShovelResult:
    """Run the pass of :func:`wheelloader.shovel.simulate` in LIGGGHTS on ``ranks`` MPI ranks
    (input and output files under ``work_dir``) and return its :class:`ShovelResult`."""
    from matplotlib.path import Path as MplPath

    from .liggghts import read_force, run_case, write_case
    from .measure import payload_mass
    from .path import payload_polygon

    pass_spec = start_clearance(pass_spec or PassSpec(), pile)
    trajectory = trajectory if trajectory is not None else standard_pass(machine, pass_spec)
    case = prepare_case(machine, pile, trajectory, pass_spec, relax_time=relax_time)
    lcase = liggghts_case(pile, case, sensor_every=sensor_every)
    work = Path(work_dir)
    write_case(lcase, work)
    with (work / "in.shovel").open("a", encoding="utf-8") as fh:  # the final state, for the payload
        fh.write("\ndump final all custom 1 final.dump id x y z radius\nrun 0\n")
    t0 = time.perf_counter()
    run_case(work, ranks=ranks, liggghts=liggghts)
    wall = time.perf_counter() - t0
    out = read_force(work)
    pos, rad = _read_dump(work / "final.dump")
    masses = pile.material_for_run().material.density_kg_m3 * 4.0 / 3.0 * np.pi * rad**3
    p = case.path
    end = payload_mass(
        pos,
        masses,
        np.array([p.position[-1, 0], 0.0, p.position[-1, 2]]),
        float(p.bucket_angle[-1]),
        MplPath(payload_polygon(machine.bucket)),
        None if case.slice_mode else 0.5 * machine.config.bucket.inner_width,
    )
    steps = int(round(out["particle_steps"] / max(out["atoms"], 1)))
    run = {
        "particles": out["atoms"],
        "spheres": out["atoms"],
        "steps": steps,
        "wall_time_s": out["loop_time_s"],
        "removed": int(pile.particle_count - out["atoms"]),
        "trapped_max": 0,
        "process_wall_time_s": wall,
    }
    return assemble(
        machine,
        pile,
        case,
        trajectory,
        out["time_s"] - relax_time,
        out["force_N"],
        out["torque_Nm"],
        np.array([trajectory.duration]),
        np.array([end]),
        run,
        window=window,
        final_positions=pos,
        final_radii=rad,
    )
