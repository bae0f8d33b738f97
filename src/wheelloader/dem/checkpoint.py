"""Checkpoints: the complete state of a :class:`~wheelloader.dem.Simulation` in one HDF5 file.

A run continued from a checkpoint is bit-for-bit identical to the unbroken run with the same
thread count (the neighbour list, contact histories, sensor accumulators and random
generator state are all saved). The file layout is versioned by :data:`CHECKPOINT_FORMAT`:

* attribute ``format`` and ``meta`` (JSON: run settings, domain, materials, interactions,
  planes, generator state);
* groups ``spheres``, ``bodies``, ``list`` (per-particle arrays and the neighbour list),
  ``state`` (flags, thread bounds, plane histories, wall accumulators), ``templates``,
  ``walls`` (sampled sensor histories) and ``meshes`` (one group per mesh wall plus the
  per-sphere mesh contact slots).

Prescribed motions given as tables are saved; Python callables cannot be and are passed
again to :func:`load`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from . import _kernels as K
from .clump import ClumpTemplate
from .contact import Interaction, Material
from .walls import MeshWall, Plane

if TYPE_CHECKING:
    from .simulation import Simulation

__all__ = ["CHECKPOINT_FORMAT", "save", "load"]

CHECKPOINT_FORMAT = "wheelloader-dem-1"

# Simulation attributes saved as they are under the ``state`` group
_STATE_ARRAYS = (
    "_flags",
    "_bounds",
    "_row_of_uid",
    "_p_ht",
    "_p_hr",
    "_p_flag",
    "_wall_acc",
    "_wall_last",
)


def _meta(sim: Simulation) -> dict[str, Any]:
    """Run settings and everything else that is not a numeric array (JSON-ready)."""
    return {
        "seed": sim.seed,
        "threads": sim.threads,
        "dt_user": sim._dt_user,
        "dt": sim._dt,
        "step_count": sim.step_count,
        "t_ref": sim._t_ref,
        "step_ref": sim._step_ref,
        "removed_count": sim.removed_count,
        "rigid": sim._rigid,
        "next_body": sim._next_body,
        "next_sphere": sim._next_sphere,
        "gravity": sim.gravity.tolist(),
        "dt_fraction": sim.dt_fraction,
        "sensor_every": sim.sensor_every,
        "max_impact_speed": sim.max_impact_speed,
        "skin": sim._skin_user,
        "overlap_tolerance": sim.overlap_tolerance,
        "domain": {
            "lo": sim.domain.lo.tolist(),
            "hi": sim.domain.hi.tolist(),
            "periodic": list(sim.domain.periodic),
        },
        "materials": [m.to_dict() for m in sim.materials],
        "interactions": [[i, j, inter.to_dict()] for (i, j), inter in sim._interactions.items()],
        "rng": sim._rng.bit_generator.state,
        "planes": [
            {
                "name": p.name,
                "point": p.point.tolist(),
                "normal": p.normal.tolist(),
                "material": p.material.name,
                "reference_point": p.reference_point.tolist(),
            }
            for p in sim.planes
        ],
    }


def save(sim: Simulation, path: str | Path) -> Path:
    """Write the complete state of ``sim`` to the HDF5 file ``path``; returns the path. A run
    continued from it is bit-for-bit identical to the unbroken run with the same thread count."""
    import h5py

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, "w") as f:
        f.attrs["format"] = CHECKPOINT_FORMAT
        f.attrs["meta"] = json.dumps(_meta(sim))
        for group, data in (("spheres", sim._s), ("bodies", sim._b), ("list", sim._list)):
            g = f.create_group(group)
            for k, v in data.items():
                g.create_dataset(k, data=v)
        g = f.create_group("state")
        for name in _STATE_ARRAYS:
            g.create_dataset(name, data=getattr(sim, name))
        g = f.create_group("templates")
        for k, t in enumerate(sim.templates):
            tg = g.create_group(str(k))
            tg.create_dataset("offsets", data=t.offsets)
            tg.create_dataset("radii", data=t.radii)
            tg.attrs["name"] = t.name
        g = f.create_group("walls")
        for w, wall in enumerate(sim.walls):
            wg = g.create_group(str(w))
            wg.attrs["name"] = wall.name
            wg.create_dataset("time", data=wall.history.time)
            wg.create_dataset("force", data=wall.history.force)
            wg.create_dataset("torque", data=wall.history.torque)
        _save_meshes(sim, f)
    return path


def _save_meshes(sim: Simulation, f: Any) -> None:
    if not sim.meshes:
        return
    g = f.create_group("meshes")
    for k, mesh in enumerate(sim.meshes):
        mg = g.create_group(str(k))
        meta = {}
        for key, value in mesh.to_dict().items():
            if isinstance(value, np.ndarray):
                mg.create_dataset(key, data=value)
            else:
                meta[key] = value
        meta["material"] = mesh.material.name
        mg.attrs["meta"] = json.dumps(meta)
    for key, value in sim._mc.items():
        g.create_dataset("slot_" + key, data=value)
    g.create_dataset("cand_off", data=sim._cand_off)
    g.create_dataset("cand_tri", data=sim._cand_tri)
    if sim._mesh_geom is not None:
        for key, value in sim._mesh_geom.items():
            g.create_dataset("geom_" + key, data=value)


def _new_simulation(cls: type[Simulation], meta: dict[str, Any], threads: int | None) -> Simulation:
    """A simulation with the saved settings, materials, interactions and counters (no particles)."""
    from .simulation import Box

    dom = meta["domain"]
    sim = cls(
        Box(dom["lo"], dom["hi"], dom["periodic"]),
        gravity=meta["gravity"],
        seed=meta["seed"],
        skin=meta["skin"],
        dt_fraction=meta["dt_fraction"],
        sensor_every=meta["sensor_every"],
        max_impact_speed=meta["max_impact_speed"],
        threads=threads if threads is not None else meta["threads"],
        overlap_tolerance=meta["overlap_tolerance"],
    )
    sim.materials = [Material.from_dict(m) for m in meta["materials"]]
    sim._interactions = {(int(i), int(j)): Interaction.from_dict(d) for i, j, d in meta["interactions"]}
    sim._rng.bit_generator.state = meta["rng"]
    for k in ("step_count", "removed_count", "next_body", "next_sphere"):
        setattr(sim, k if k in ("step_count", "removed_count") else "_" + k, int(meta[k]))
    sim._dt_user, sim._dt = meta["dt_user"], meta["dt"]
    sim._t_ref, sim._step_ref, sim._rigid = (
        float(meta["t_ref"]),
        int(meta["step_ref"]),
        bool(meta["rigid"]),
    )
    return sim


def load(
    cls: type[Simulation],
    path: str | Path,
    motions: dict[str, Any] | None = None,
    threads: int | None = None,
) -> Simulation:
    """Restore a simulation saved by :func:`save` (``Simulation.load(path)``).

    Prescribed motions given as tables are restored; callables cannot be saved: pass them
    again as ``motions={"mesh name": PrescribedMotion.from_callable(f)}`` (the loader names
    any that are missing). ``threads`` other than the saved count continue the run, but no
    longer bit-identically.
    """
    import h5py

    path = Path(path)
    if not path.exists():
        raise InputError(field="path", value=str(path), allowed="the checkpoint file must exist")
    try:
        handle = h5py.File(path, "r")
    except OSError:
        raise InputError(field="checkpoint", value=str(path), source=str(path),
                         allowed=f"an HDF5 {CHECKPOINT_FORMAT} checkpoint written by Simulation.save "
                         "(this file is not HDF5)") from None
    with handle as f:
        if f.attrs.get("format") != CHECKPOINT_FORMAT:
            raise InputError(
                field="format",
                value=f.attrs.get("format"),
                source=str(path),
                allowed=f"must be a {CHECKPOINT_FORMAT} checkpoint",
            )
        meta = json.loads(f.attrs["meta"])
        sim = _new_simulation(cls, meta, threads)
        sim._s = {k: np.ascontiguousarray(f["spheres"][k][()]) for k in f["spheres"]}
        sim._b = {k: np.ascontiguousarray(f["bodies"][k][()]) for k in f["bodies"]}
        sim._list = {k: np.ascontiguousarray(f["list"][k][()]) for k in f["list"]}
        for name in f["state"]:
            setattr(sim, name, np.ascontiguousarray(f["state"][name][()]))
        sim.templates = [
            ClumpTemplate(
                f["templates"][str(k)]["offsets"][()],
                f["templates"][str(k)]["radii"][()],
                name=str(f["templates"][str(k)].attrs["name"]),
            )
            for k in range(len(f["templates"]))
        ]
        mats = {m.name: m for m in sim.materials}
        for p in meta["planes"]:
            plane = Plane(p["point"], p["normal"], mats[p["material"]], p["name"], p["reference_point"])
            sim.planes.append(plane)
        _load_meshes(sim, f, mats, motions or {}, path)
        for w, wall in enumerate(sim.walls):
            wg = f["walls"][str(w)]
            if isinstance(wall, Plane):  # a mesh's history travels in its own group
                wall.history.record(wg["time"][()], wg["force"][()], wg["torque"][()])
            wall.force = sim._wall_last[w, :3].copy()
            wall.torque = sim._wall_last[w, 3:].copy()
    if sim.threads != meta["threads"]:
        sim._flags[K.F_FORCE_REBUILD] = 1  # new thread partition; results are no longer bit-identical
    sim._invalidate_order()
    return sim


def _load_meshes(
    sim: Simulation, f: Any, mats: dict[str, Material], motions: dict[str, Any], path: Path
) -> None:
    if "meshes" not in f:
        return
    g = f["meshes"]
    k = 0
    while str(k) in g:
        mg = g[str(k)]
        meta = json.loads(mg.attrs["meta"])
        d = {key: mg[key][()] for key in mg}
        d.update(meta)
        name = meta["name"]
        if meta.get("motion_kind") == "callable" and name not in motions:
            raise InputError(
                field=f"motions[{name!r}]",
                value=None,
                source=str(path),
                allowed=f"mesh {name!r} moved on a Python callable, which cannot be saved: "
                f"re-attach it with Simulation.load(path, motions={{{name!r}: ...}})",
            )
        wall = MeshWall.from_dict(d, motion=motions.get(name), material=mats[meta["material"]])
        sim.meshes.append(wall)
        k += 1
    unknown = set(motions) - {m.name for m in sim.meshes}
    if unknown:
        raise InputError(
            field="motions",
            value=sorted(unknown),
            source=str(path),
            allowed=f"names must be meshes of the checkpoint: {[m.name for m in sim.meshes]}",
        )
    sim._mc = {key[5:]: np.ascontiguousarray(g[key][()]) for key in g if key.startswith("slot_")}
    sim._cand_off = np.ascontiguousarray(g["cand_off"][()])
    sim._cand_tri = np.ascontiguousarray(g["cand_tri"][()])
    if "geom_tris_body" in g:
        sim._mesh_geom = {key[5:]: np.ascontiguousarray(g[key][()]) for key in g if key.startswith("geom_")}
