"""STL triangle-mesh input and output for mesh walls.

Coordinates are read and written as stored, in metres (convert CAD files in mm before use,
e.g. ``vertices * 1e-3``). STL stores single-precision floats and one vertex triple per
facet; :func:`read_stl` merges coincident vertices (trimesh) so shared edges and vertices
are recognised by the sphere-mesh contact de-duplication.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from wheelloader.errors import InputError

__all__ = ["read_stl", "write_stl"]


def _triangle_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = vertices[faces]
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


_NOT_STL = ("not an STL file: neither binary (80-byte header, facet count matching the file size) "
            "nor ASCII ('solid', 'facet normal', 'vertex' lines)")


def load_trimesh(path: str | os.PathLike[str], *, process: bool = True) -> Any:
    """The one STL reader of the package: ``trimesh.Trimesh`` of ``path`` with finite vertices
    and at least one facet, or an InputError naming the file and what an STL must be."""
    import trimesh

    p = Path(path)
    if not p.is_file():
        raise InputError(field="path", value=str(p), allowed="must be an existing STL file", source=str(p))
    try:
        mesh = trimesh.load_mesh(str(p), file_type="stl", process=process)
    except Exception:  # trimesh raises many types (even ModuleNotFoundError) for corrupt files
        raise InputError(_NOT_STL, source=str(p)) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"holds no triangles ({_NOT_STL})", source=str(p))
    if not np.all(np.isfinite(np.asarray(mesh.vertices, dtype=float))):
        raise InputError(
            field="vertices", value="non-finite", allowed="must be finite numbers", source=str(p)
        )
    return mesh


def read_stl(
    path: str | os.PathLike[str], *, remove_degenerate: bool = False, scale: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Read an ASCII or binary STL file.

    Parameters
    ----------
    path:
        The ``.stl`` file.
    remove_degenerate:
        Drop zero-area facets (CAD slivers) instead of returning them; :class:`MeshWall`
        rejects degenerate triangles.
    scale:
        Factor applied to the coordinates (e.g. ``1e-3`` for a file in millimetres).

    Returns
    -------
    vertices:
        ``(n, 3)`` float64 coordinates [m] (times ``scale``), duplicates merged.
    faces:
        ``(m, 3)`` int64 vertex indices per triangle, in the file's facet order and winding.

    Raises :class:`InputError` if the file is missing, unreadable, not an STL, or has no facets.
    """
    p = Path(path)
    s = float(scale)
    if not np.isfinite(s) or s <= 0.0:
        raise InputError(field="scale", value=scale, allowed="must be finite and > 0")
    mesh = load_trimesh(p, process=False)
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    # merge exactly coincident vertices (STL repeats every vertex per facet)
    unique, inverse = np.unique(vertices, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    # keep first-occurrence order so vertex numbering follows the file
    first = np.full(unique.shape[0], vertices.shape[0], dtype=np.int64)
    np.minimum.at(first, inverse, np.arange(vertices.shape[0]))
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    vertices = unique[order]
    faces = rank[inverse[faces]]
    if remove_degenerate:
        keep = _triangle_areas(vertices, faces) > 0.0
        keep &= (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 2] != faces[:, 0])
        faces = faces[keep]
        if faces.shape[0] == 0:
            raise InputError(field="facets", value=0, allowed="all facets are degenerate", source=str(p))
        used = np.unique(faces)
        remap = np.full(vertices.shape[0], -1, dtype=np.int64)
        remap[used] = np.arange(used.size)
        vertices = vertices[used]
        faces = remap[faces]
    return np.ascontiguousarray(vertices * s), np.ascontiguousarray(faces)


def write_stl(path: str | os.PathLike[str], vertices: Any, faces: Any, *, ascii: bool = False) -> str:
    """Write triangles ``vertices (n, 3)`` [m], ``faces (m, 3)`` (0-based indices) as STL.

    Binary by default (``ascii=True`` for text). Facet normals follow the right-hand rule of
    each face's vertex order. Coordinates are stored in single precision (STL format).
    Returns the path written.
    """
    import trimesh

    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 3:
        raise InputError(field="vertices", value=v.shape, allowed="must have shape (n >= 3, 3) [m]")
    if not np.all(np.isfinite(v)):
        raise InputError(field="vertices", value="non-finite", allowed="must be finite numbers [m]")
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] < 1 or not np.issubdtype(f.dtype, np.integer):
        raise InputError(
            field="faces", value=f.shape, allowed="must be an integer array of shape (m >= 1, 3)"
        )
    if f.min() < 0 or f.max() >= v.shape[0]:
        raise InputError(
            field="faces",
            value=(int(f.min()), int(f.max())),
            allowed=f"indices must lie in 0..{v.shape[0] - 1}",
        )
    p = Path(path)
    mesh = trimesh.Trimesh(vertices=v, faces=f.astype(np.int64), process=False, validate=False)
    data = mesh.export(file_type="stl_ascii" if ascii else "stl")
    mode = "w" if isinstance(data, str) else "wb"
    with open(p, mode) as fh:
        fh.write(data)
    return str(p)
