"""Python side of the compiled time loop: the mesh poses a call of the loop runs on.

A moving mesh's pose, velocity and sensor reference point are tabulated for a bounded
window of steps (:data:`MESH_WINDOW_STEPS`); one call of the compiled loop never runs past
its window, and an early return (a particle left the box, a spatial sort) resumes inside
the same window without evaluating the motions again. The cost of moving meshes is thus
linear in the steps run and their memory bounded, whatever the run's length.

Units: SI (m, s, rad).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .clump import quat_to_matrix

__all__ = ["MESH_WINDOW_STEPS", "PoseWindow", "tabulate_poses"]

#: Steps of mesh poses tabulated at once (2 x 500 x 16 doubles per mesh: 64 kB).
MESH_WINDOW_STEPS = 500


@dataclass
class PoseWindow:
    """Mesh poses for the steps ``first + 1 .. first + len`` (row k: the step that ends at
    step count ``first + k + 1``), valid while ``key`` (time step, time origin, meshes and
    motions) is unchanged.

    ``pose`` (S, M, 7) position [m] and w-x-y-z quaternion; ``vel`` (S, M, 6) linear [m/s]
    and angular [rad/s] velocity; ``ref`` (S, M, 3) sensor torque reference point [m].
    """

    key: tuple[Any, ...]
    first: int
    pose: np.ndarray
    vel: np.ndarray
    ref: np.ndarray

    @property
    def end(self) -> int:
        """Step count after the last tabulated step."""
        return self.first + self.pose.shape[0]

    def holds(self, key: tuple[Any, ...], step: int, nsteps: int = 1) -> bool:
        """True when the window covers ``nsteps`` steps from step count ``step`` under ``key``."""
        return self.key == key and self.first <= step and step + nsteps <= self.end


def tabulate_poses(meshes: list[Any], key: tuple[Any, ...], first: int, times: np.ndarray) -> PoseWindow:
    """Evaluate every mesh's motion at ``times`` (S,) [s], one vectorised call per mesh.

    A mesh without a motion sits at the identity pose with zero velocity.
    """
    S, M = times.shape[0], len(meshes)
    pose = np.zeros((S, M, 7))
    vel = np.zeros((S, M, 6))
    ref = np.zeros((S, M, 3))
    for k, mesh in enumerate(meshes):
        if mesh.motion is None:
            pose[:, k, 3] = 1.0
            ref[:, k] = mesh.reference_point
            continue
        x, q = mesh.motion.poses(times)
        v, w = mesh.motion.velocities(times)
        pose[:, k, :3], pose[:, k, 3:] = x, q
        vel[:, k, :3], vel[:, k, 3:] = v, w
        ref[:, k] = x + np.einsum("kij,j->ki", quat_to_matrix(q), mesh.reference_point)
    return PoseWindow(key, first, pose, vel, ref)
