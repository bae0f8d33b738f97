"""PNG plots (matplotlib, Agg): bucket profile, linkage at given strokes, cutting-edge envelope."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .geometry import Bucket
from .machine import Machine

__all__ = ["plot_profile", "plot_linkage", "plot_envelope", "write_machine_figures"]


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _finish(plt, fig, ax, path: Path, title: str, xlabel: str, ylabel: str) -> Path:
    """Equal axes, labels, legend and grid; save the PNG and close the figure."""
    ax.set_aspect("equal")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_profile(bucket: Bucket, path: str | Path, title: str = "") -> Path:
    """Bucket cross-section in the body frame [m]: inner/outer profile, strike line, heap, CG."""
    plt = _figure()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    sec = bucket._section
    cap = bucket.capacity
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(*sec["inner"].T, "k-", lw=1.5, label="inner profile")
    ax.plot(*sec["outer"].T, color="0.5", lw=1, label="outer surface")
    st = bucket.strike_line(16)
    ax.plot(*st.T, "b--", lw=1, label="strike line / side-plate edge")
    tip, top = bucket.cutting_edge, bucket.top_edge
    mid = 0.5 * (tip + top)
    d = (top - tip) / np.linalg.norm(top - tip)
    up = np.array([d[1], -d[0]])
    heap = np.array([tip, mid + up * cap.strike_length_m / 4, top])
    ax.plot(*heap.T, "g:", lw=1, label="2:1 heap (ISO 7546)")
    ax.plot(0, 0, "ro", label="hinge pin (body origin)")
    ax.plot(*bucket.shell_cg, "kx", label="shell CG")
    title = title or f"struck {cap.struck_m3:.2f} m3, heaped {cap.heaped_m3:.2f} m3"
    return _finish(plt, fig, ax, path, title, "x body [m]", "z body [m]")


def _draw_pose(ax, machine: Machine, s1: float, s2: float, color: str, label: str | None) -> None:
    pose = machine.linkage.solve(s1, s2)
    p = pose.points
    seg = [("A", "D"), ("D", "F"), ("F", "G"), ("A", "F"), ("A", "G")]
    for a, b in seg:
        ax.plot(*np.array([p[a], p[b]]).T, color=color, lw=2)
    for a, b in (("H", "F"), ("F", "K"), ("H", "K")):
        ax.plot(*np.array([p[a], p[b]]).T, color=color, lw=1.5)
    ax.plot(*np.array([p["K"], p["J"]]).T, color=color, lw=1.2)
    for a, b in (("C", "D"), ("E", "H")):
        ax.plot(*np.array([p[a], p[b]]).T, color=color, lw=4, alpha=0.5)
    outline = np.array([pose.bucket_point(q) for q in machine.bucket._section["outer"]])
    ax.plot(*outline.T, color=color, lw=1.5, label=label)
    ax.plot(*np.array([p["G"], p["J"]]).T, color=color, lw=1, ls=":")


def plot_linkage(machine: Machine, strokes: list[tuple[float, float]], path: str | Path) -> Path:
    """Side view of the Z-bar linkage and bucket at each (lift, tilt) stroke pair [m]."""
    if not strokes:
        raise InputError(field="strokes", value=strokes, allowed="at least one (lift, tilt) pair")
    plt = _figure()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 6))
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(strokes)))
    for (s1, s2), c in zip(strokes, colors, strict=True):
        _draw_pose(ax, machine, s1, s2, c, f"lift {s1:.2f} m, tilt {s2:.2f} m")
    r = machine.vehicle.tyre_rolling_radius
    for x in (0.0, -machine.vehicle.wheelbase):
        ax.add_patch(plt.Circle((x, r), r, fill=False, color="0.4"))
    ax.axhline(0.0, color="k", lw=0.8)
    return _finish(plt, fig, ax, path, f"{machine.name}: Z-bar linkage", "x machine frame [m]", "z [m]")


def plot_envelope(machine: Machine, path: str | Path, n: int = 25) -> Path:
    """Cutting-edge envelope: tip paths over the lift range at fixed tilt strokes, and the
    tip sweep over the tilt range at fixed lift strokes (unreachable poses are skipped)."""
    plt = _figure()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lk = machine.linkage
    s1max, s2max = lk.stroke_limits
    tip = machine.bucket.cutting_edge
    fig, ax = plt.subplots(figsize=(7, 6))

    def tip_path(pairs) -> np.ndarray:
        pts = []
        for s1, s2 in pairs:
            try:
                pts.append(lk.solve(s1, s2).bucket_point(tip))
            except InputError:  # unreachable pose: skipped
                continue
        return np.array(pts).reshape(-1, 2)

    for s2 in np.linspace(0.0, s2max, 5):
        pts = tip_path((s1, s2) for s1 in np.linspace(0.0, s1max, n))
        if len(pts):
            ax.plot(*pts.T, lw=1.2, label=f"tilt {s2:.2f} m")
    for s1 in np.linspace(0.0, s1max, 5):
        pts = tip_path((s1, s2) for s2 in np.linspace(0.0, s2max, n))
        if len(pts):
            ax.plot(*pts.T, "k:", lw=0.8)
    hinge = np.array([lk.solve(s1, machine.dig_strokes[1]).hinge for s1 in np.linspace(0, s1max, n)])
    ax.plot(*hinge.T, "r--", lw=1, label="hinge pin")
    ax.axhline(0.0, color="k", lw=0.8)
    title = f"{machine.name}: cutting-edge envelope"
    return _finish(plt, fig, ax, path, title, "x machine frame [m]", "z [m]")


def write_machine_figures(machine: Machine, out_dir: str | Path) -> dict[str, str]:
    """Profile, linkage and envelope PNGs and the bucket STL of ``machine`` under ``out_dir``;
    returns their paths by kind (``profile_png``, ``mesh_stl``, ``linkage_png``, ``envelope_png``)."""
    out_dir = Path(out_dir)
    stem = machine.name
    strokes = machine.standard_strokes()
    return {
        "profile_png": str(plot_profile(machine.bucket, out_dir / f"{stem}_profile.png", title=stem)),
        "mesh_stl": str(machine.bucket.export_stl(out_dir / f"{stem}_bucket.stl")),
        "linkage_png": str(plot_linkage(machine, strokes, out_dir / f"{stem}_linkage.png")),
        "envelope_png": str(plot_envelope(machine, out_dir / f"{stem}_envelope.png")),
    }
