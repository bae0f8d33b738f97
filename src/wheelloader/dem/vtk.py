"""VTK output for ParaView: particles as points, mesh walls as triangles, a .pvd time series.

- :func:`write_particles_vtk` -- one ``.vtu`` file of sphere centres with point data
  (radius, velocity, ...); in ParaView apply the *Point Gaussian* representation or a
  *Glyph* filter (sphere, scale array ``radius``, scale factor 2: the glyph size is a
  diameter) to see the spheres.
- :func:`write_mesh_vtk` -- one ``.vtu`` file of triangles (VTK_TRIANGLE cells).
- :class:`PVDCollection` -- the ``.pvd`` index that makes ParaView play the files in time.
- :class:`VTKWriter` -- a simulation writer (``sim.add_writer``) that writes a frame every N
  steps and/or every T seconds of simulated time.

All coordinates in m, velocities in m/s, angular velocities in rad/s, forces in N, times in s.
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from wheelloader.errors import InputError

__all__ = ["write_particles_vtk", "write_mesh_vtk", "PVDCollection", "VTKWriter"]

_VTK_TRIANGLE = 5


def _xyz(points: Any, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(field=name, value=p.shape, allowed="must have shape (n, 3) [m]")
    return (np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]), np.ascontiguousarray(p[:, 2]))


def _vtk_array(name: str, value: Any, n: int) -> np.ndarray | tuple[np.ndarray, ...]:
    """A pyevtk data entry: a contiguous (n,) array, or a tuple of three for an (n, 3) vector."""
    a = np.asarray(value)
    if a.dtype == np.bool_:
        a = a.astype(np.uint8)
    elif not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
        raise InputError(field=name, value=str(a.dtype), allowed="must be a numeric array")
    if a.shape == (n,):
        return np.ascontiguousarray(a)
    if a.shape == (n, 3):
        return tuple(np.ascontiguousarray(a[:, k]) for k in range(3))
    raise InputError(field=name, value=a.shape, allowed=f"must have shape ({n},) or ({n}, 3)")


def _stem(path_stem: str | os.PathLike[str]) -> str:
    s = str(path_stem)
    if s.endswith(".vtu"):
        s = s[:-4]  # pyevtk appends the extension itself
    Path(s).parent.mkdir(parents=True, exist_ok=True)
    return s


def _write_empty_vtu(stem: str, data: dict[str, Any]) -> str:
    """A valid .vtu with no points (pyevtk refuses empty pieces), keeping the array names so
    ParaView sees the same fields in every frame of a series (e.g. before insertion)."""
    root = ET.Element("VTKFile", type="UnstructuredGrid", version="0.1", byte_order="LittleEndian")
    piece = ET.SubElement(ET.SubElement(root, "UnstructuredGrid"), "Piece", NumberOfPoints="0",
                          NumberOfCells="0")

    def empty_array(parent: ET.Element, **attrs: str) -> None:
        ET.SubElement(parent, "DataArray", format="ascii", **attrs).text = " "  # no values

    empty_array(ET.SubElement(piece, "Points"), type="Float64", NumberOfComponents="3")
    cells = ET.SubElement(piece, "Cells")
    for name, kind in (("connectivity", "Int64"), ("offsets", "Int64"), ("types", "UInt8")):
        empty_array(cells, type=kind, Name=name)
    pd = ET.SubElement(piece, "PointData")
    for name, value in data.items():
        ncomp = "3" if isinstance(value, tuple) else "1"
        empty_array(pd, type="Float64", Name=name, NumberOfComponents=ncomp)
    path = stem + ".vtu"
    ET.ElementTree(root).write(path, xml_declaration=True, encoding="utf-8")
    return path


def write_particles_vtk(
    path_stem: str | os.PathLike[str],
    positions: Any,
    radii: Any,
    point_data: dict[str, Any] | None = None,
) -> str:
    """Write spheres as a VTK unstructured grid of points; returns the path of the ``.vtu``.

    ``positions`` (n, 3) [m]; ``radii`` (n,) [m] is always written as the point array
    ``radius``; ``point_data`` maps names to (n,) or (n, 3) arrays (e.g. ``velocity`` [m/s],
    ``angular_velocity`` [rad/s], ``body`` id, ``contact_force_magnitude`` [N]).
    """
    x, y, z = _xyz(positions, "positions")
    n = x.size
    data: dict[str, Any] = {"radius": _vtk_array("radii", np.asarray(radii, dtype=np.float64), n)}
    for name, value in (point_data or {}).items():
        if name != "radius":
            data[str(name)] = _vtk_array(str(name), value, n)
    if n == 0:
        return _write_empty_vtu(_stem(path_stem), data)
    from pyevtk.hl import pointsToVTK

    return str(pointsToVTK(_stem(path_stem), x, y, z, data=data))


def write_mesh_vtk(
    path_stem: str | os.PathLike[str],
    vertices: Any,
    faces: Any,
    cell_data: dict[str, Any] | None = None,
    point_data: dict[str, Any] | None = None,
) -> str:
    """Write a triangle mesh (``vertices`` (n, 3) [m], ``faces`` (m, 3) indices) as a ``.vtu``.

    ``cell_data`` maps names to (m,) or (m, 3) arrays per triangle, ``point_data`` to (n,) or
    (n, 3) arrays per vertex. Returns the path written.
    """
    x, y, z = _xyz(vertices, "vertices")
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3 or (f.size and not np.issubdtype(f.dtype, np.integer)):
        raise InputError(field="faces", value=f.shape, allowed="must be integer indices, shape (m, 3)")
    if f.size and (f.min() < 0 or f.max() >= x.size):
        raise InputError(field="faces", value=(int(f.min()), int(f.max())),
                         allowed=f"indices must lie in [0, {x.size - 1}]")
    m = f.shape[0]
    conn = np.ascontiguousarray(f.astype(np.int64).ravel())
    offsets = np.arange(3, 3 * m + 1, 3, dtype=np.int64)
    types = np.full(m, _VTK_TRIANGLE, dtype=np.uint8)
    cells = {str(k): _vtk_array(str(k), v, m) for k, v in (cell_data or {}).items()} or None
    points = {str(k): _vtk_array(str(k), v, x.size) for k, v in (point_data or {}).items()} or None
    from pyevtk.hl import unstructuredGridToVTK

    return str(unstructuredGridToVTK(_stem(path_stem), x, y, z, connectivity=conn, offsets=offsets,
                                     cell_types=types, cellData=cells, pointData=points))


class PVDCollection:
    """A ParaView ``.pvd`` collection: a list of (time [s], file, part) entries.

    File names are stored relative to the ``.pvd``'s directory, so the output folder can be
    moved. ``save()`` rewrites the whole file (cheap; call it after every frame so a run that
    stops early still leaves a valid collection).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        p = Path(path)
        self.path = p if p.suffix == ".pvd" else p.with_suffix(".pvd")
        self.entries: list[tuple[float, str, int]] = []

    def add(self, time: float, filename: str | os.PathLike[str], part: int = 0) -> None:
        """Register ``filename`` as the dataset of ``part`` at simulated ``time`` [s].

        An absolute path or an existing file is stored relative to the ``.pvd``'s folder; any
        other name is stored as given (taken as already relative to that folder).
        """
        t = float(time)
        if not math.isfinite(t):
            raise InputError(field="time", value=time, allowed="must be finite [s]")
        f = Path(filename)
        rel = os.path.relpath(f.resolve(), self.path.parent.resolve()) if f.is_absolute() or f.exists() \
            else str(f)
        self.entries.append((t, Path(rel).as_posix(), int(part)))

    def save(self) -> str:
        """Write the ``.pvd`` file; returns its path."""
        root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
        coll = ET.SubElement(root, "Collection")
        for t, f, part in self.entries:
            ET.SubElement(coll, "DataSet", timestep=repr(t), group="", part=str(part), file=f)
        ET.indent(root)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        ET.ElementTree(root).write(self.path, xml_declaration=True, encoding="utf-8")
        return str(self.path)


def _safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name)) or "mesh"


class VTKWriter:
    """Writes simulation frames for ParaView; attach with ``sim.add_writer(VTKWriter(...))``.

    A frame is due every ``every_steps`` steps (step 0 included) and/or whenever simulated time
    has passed the next multiple of ``every_time`` [s]; with neither given every call is due
    (one-off snapshots). Each frame writes ``<prefix>_particles_<k>.vtu`` (sphere centres with
    radius, velocity, angular_velocity, body, contact_force_magnitude) and
    ``<prefix>_<mesh name>_<k>.vtu`` per mesh wall (triangles in the world frame, with the
    wall's force [N] and torque [N m] as cell data), and updates ``<prefix>.pvd`` (all parts:
    part 0 particles, part i the i-th mesh) and one ``.pvd`` per part.

    ``write(sim)`` reads only ``sim.time``, ``sim.step_count``, ``sim.spheres`` (positions,
    radii, body, velocities, angular_velocities, contact_force_magnitude) and ``sim.meshes``.
    """

    def __init__(self, directory: str | os.PathLike[str], every_steps: int | None = None,
                 every_time: float | None = None, prefix: str = "frame") -> None:
        if every_steps is not None and (isinstance(every_steps, bool) or not isinstance(
                every_steps, (int, np.integer)) or every_steps < 1):
            raise InputError(field="every_steps", value=every_steps, allowed="must be an integer >= 1")
        if every_time is not None and not (math.isfinite(every_time) and every_time > 0):
            raise InputError(field="every_time", value=every_time, allowed="must be finite and > 0 s")
        if not prefix or _safe_name(prefix) != prefix:
            raise InputError(field="prefix", value=prefix, allowed="letters, digits, '_', '-', '.' only")
        self.directory = Path(directory)
        self.every_steps = None if every_steps is None else int(every_steps)
        self.every_time = None if every_time is None else float(every_time)
        self.prefix = prefix
        self.frames = 0
        self._last_step: int | None = None
        self._next_time = 0.0
        self._pvd = PVDCollection(self.directory / f"{prefix}.pvd")
        self._part_pvds: dict[str, PVDCollection] = {}

    def _time_tolerance(self) -> float:
        # simulated time is a sum of float steps: accept a frame a hair before its nominal time
        return 1e-9 * (self.every_time or 0.0) + 1e-15

    def due(self, step: int, time: float) -> bool:
        """True if a frame should be written at this ``step`` / ``time`` [s] (no state change)."""
        if self._last_step is not None and int(step) == self._last_step:
            return False  # this step is already written
        if self.every_steps is None and self.every_time is None:
            return True
        if self.every_steps is not None and int(step) % self.every_steps == 0:
            return True
        return self.every_time is not None and float(time) >= self._next_time - self._time_tolerance()

    def next_step(self, step: int, time: float, dt: float) -> int:
        """The first step number > ``step`` at which a frame is due, for a time step ``dt`` [s]
        (lets the simulation run its compiled loop in chunks up to the next frame)."""
        candidates = []
        if self.every_steps is not None:
            candidates.append((int(step) // self.every_steps + 1) * self.every_steps)
        if self.every_time is not None and dt > 0:
            next_time = self._next_time
            if float(time) >= next_time - self._time_tolerance():
                next_time = self._advance_time(float(time))
            k = math.ceil((next_time - float(time) - self._time_tolerance()) / dt)
            candidates.append(int(step) + max(k, 1))
        return min(candidates) if candidates else int(step) + 1

    def _advance_time(self, time: float) -> float:
        assert self.every_time is not None
        return (math.floor((time + self._time_tolerance()) / self.every_time) + 1) * self.every_time

    def _add(self, part_name: str, part: int, time: float, path: str) -> None:
        self._pvd.add(time, path, part)
        pvd = self._part_pvds.get(part_name)
        if pvd is None:
            pvd = PVDCollection(self.directory / f"{self.prefix}_{part_name}.pvd")
            self._part_pvds[part_name] = pvd
        pvd.add(time, path, 0)
        pvd.save()

    def write(self, sim: Any) -> list[str]:
        """Write one frame of ``sim``; returns the files written (the .vtu files)."""
        time = float(sim.time)
        step = int(sim.step_count)
        k = self.frames
        sp = sim.spheres
        files = [write_particles_vtk(
            self.directory / f"{self.prefix}_particles_{k:06d}", sp.positions, sp.radii,
            {"velocity": sp.velocities, "angular_velocity": sp.angular_velocities,
             "body": np.asarray(sp.body, dtype=np.int64),
             "contact_force_magnitude": sp.contact_force_magnitude})]
        self._add("particles", 0, time, files[0])
        used: set[str] = set()
        for i, mesh in enumerate(sim.meshes, start=1):
            name = _safe_name(getattr(mesh, "name", f"mesh{i}"))
            if name in used or name == "particles":
                name = f"{name}_{i}"
            used.add(name)
            tris = np.asarray(mesh.triangles_world(time), dtype=np.float64)
            m = tris.shape[0]
            # triangles_world is exactly the geometry the contacts used; corners are not shared
            verts = tris.reshape(-1, 3)
            faces = np.arange(3 * m, dtype=np.int64).reshape(m, 3)
            force = np.asarray(getattr(mesh, "force", np.zeros(3)), dtype=np.float64).reshape(3)
            torque = np.asarray(getattr(mesh, "torque", np.zeros(3)), dtype=np.float64).reshape(3)
            cells = {"force": np.tile(force, (m, 1)), "torque": np.tile(torque, (m, 1))}
            path = write_mesh_vtk(self.directory / f"{self.prefix}_{name}_{k:06d}", verts, faces, cells)
            files.append(path)
            self._add(name, i, time, path)
        self._pvd.save()
        self.frames += 1
        self._last_step = step
        if self.every_time is not None:
            self._next_time = self._advance_time(time)
        return files
