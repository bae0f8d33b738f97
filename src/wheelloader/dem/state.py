"""The state the compiled time loop takes whole: typed containers of contiguous arrays.

Every container is a :class:`typing.NamedTuple` of numpy arrays (and a few scalars), a type
numba accepts as a kernel argument (Lam, Pitrou and Seibert, "Numba: a LLVM-based Python
JIT compiler", LLVM-HPC 2015; numba documentation, "Supported Python features: tuples").
The arrays are shared, not copied: a kernel writing ``spheres.pos[i, 0]`` writes the
simulation's array. The containers themselves are immutable, so a kernel that swaps or
regrows arrays (the neighbour list) returns new containers in a :class:`ChunkResult`.

Shapes use ``n`` spheres, ``nb`` bodies, ``m`` materials, ``P`` planes, ``M`` meshes,
``W = P + M`` walls, ``T`` work chunks (threads), ``S`` steps of the call, ``K`` mesh
contact slots per sphere (``mesh.MAX_MESH_CONTACTS``). SI units throughout.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "Spheres",
    "Bodies",
    "PairTables",
    "NeighbourList",
    "Planes",
    "Meshes",
    "MeshSlots",
    "MeshScratch",
    "Sensors",
    "Work",
    "RunControl",
    "ChunkResult",
    "Domain",
    "PairFactors",
    "PairScratch",
]


class Spheres(NamedTuple):
    """Sphere arrays in the internal (spatially sorted) order.

    ``pos, vel, omg`` (n, 3) [m, m/s, rad/s]; ``force, torque`` (n, 3) contact force [N] and
    torque [N m] (gravity excluded); ``ref`` (n, 3) position at the last neighbour build [m];
    ``rad`` (n,) [m]; ``mat, uid, body`` (n,) material index, unique id, owning body;
    ``meff, ieff`` (n,) mass [kg] and moment of inertia [kg m^2] used in contacts (the body's
    for a clump sphere); ``invm, invI`` (n,) inverse mass [1/kg] and inertia [1/(kg m^2)];
    ``off`` (n, 3) body-frame offset from the body centre [m] (clumps).
    """

    pos: np.ndarray
    vel: np.ndarray
    omg: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    ref: np.ndarray
    rad: np.ndarray
    mat: np.ndarray
    uid: np.ndarray
    body: np.ndarray
    meff: np.ndarray
    ieff: np.ndarray
    invm: np.ndarray
    invI: np.ndarray
    off: np.ndarray


class Bodies(NamedTuple):
    """Rigid bodies (clumps; only touched when the run is rigid).

    ``pos, vel`` (nb, 3) centre of mass [m, m/s]; ``L`` (nb, 3) world angular momentum
    [kg m^2/s]; ``q`` (nb, 4) orientation w-x-y-z; ``omg`` (nb, 3) [rad/s]; ``force, torque``
    (nb, 3) [N, N m]; ``invm`` (nb,) [1/kg]; ``invI`` (nb, 3) inverse principal inertia
    [1/(kg m^2)]; ``start`` (nb + 1,) index of each body's first sphere.
    """

    pos: np.ndarray
    vel: np.ndarray
    L: np.ndarray
    q: np.ndarray
    omg: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    invm: np.ndarray
    invI: np.ndarray
    start: np.ndarray


class PairTables(NamedTuple):
    """Per-material-pair contact parameters (m, m), from ``contact.interaction_table``.

    ``e_star`` effective Young's modulus [Pa]; ``g_star`` effective shear modulus [Pa];
    ``beta`` damping ratio factor [-]; ``mu_s`` static and ``mu_r`` rolling friction
    coefficients [-]; ``eta_r`` epsd rolling damping ratio [-]; ``model`` rolling model code
    (``contact.ROLL_*``).
    """

    e_star: np.ndarray
    g_star: np.ndarray
    beta: np.ndarray
    mu_s: np.ndarray
    mu_r: np.ndarray
    eta_r: np.ndarray
    model: np.ndarray


class NeighbourList(NamedTuple):
    """A Verlet half list in CSR form with the contact history of each listed pair.

    ``off`` (n + 1,) row offsets; ``j`` partner sphere; ``uid`` partner uid (rows sorted by
    it); ``ht`` (L, 3) tangential spring displacement [m]; ``hr`` (L, 3) epsd rolling torque
    [N m] (the ``ht`` array again when no pair uses epsd); ``row`` owning row of each slot.
    Two lists alternate: the one in use and a spare the next build writes into.
    """

    off: np.ndarray
    j: np.ndarray
    uid: np.ndarray
    ht: np.ndarray
    hr: np.ndarray
    row: np.ndarray


class Planes(NamedTuple):
    """Fixed infinite planes.

    ``point, normal`` (P, 3) a point [m] and the unit normal into the particle side;
    ``mat`` (P,) material index; ``ref`` (P, 3) torque reference point [m]; ``ht, hr``
    (P, n, 3) tangential history [m] and epsd rolling torque [N m] per sphere (``hr`` is
    ``ht`` when unused); ``flag`` (n,) bit p set: sphere touched plane p at the last step.
    """

    point: np.ndarray
    normal: np.ndarray
    mat: np.ndarray
    ref: np.ndarray
    ht: np.ndarray
    hr: np.ndarray
    flag: np.ndarray


class Meshes(NamedTuple):
    """Triangle-mesh walls and their per-step poses for the steps of one call.

    ``tris_body`` (nt, 3, 3) corners in the body frame [m]; ``tri_mesh`` (nt,) owning mesh;
    ``tris_world`` (nt, 3, 3) current world corners [m]; ``tris_cand`` the corners at the
    last candidate build [m]; ``pose`` (S, M, 7) position [m] and w-x-y-z quaternion;
    ``vel`` (S, M, 6) linear [m/s] and angular [rad/s] velocity; ``ref`` (S, M, 3) torque
    reference point [m]; ``moving`` (M,) has a motion; ``mat`` (M,) material index;
    ``any_moving`` any mesh moves; ``cand_off`` (n + 1,), ``cand_tri`` sphere-triangle
    candidate lists in CSR form.
    """

    tris_body: np.ndarray
    tri_mesh: np.ndarray
    tris_world: np.ndarray
    tris_cand: np.ndarray
    pose: np.ndarray
    vel: np.ndarray
    ref: np.ndarray
    moving: np.ndarray
    mat: np.ndarray
    any_moving: bool
    cand_off: np.ndarray
    cand_tri: np.ndarray


class MeshSlots(NamedTuple):
    """Per-sphere mesh contact history, ``K`` slots each: ``mesh`` (n, K) mesh index,
    ``normal`` (n, K, 3) unit contact normal, ``valid`` (n, K), ``ht`` (n, K, 3) tangential
    displacement [m], ``hr`` (n, K, 3) epsd rolling torque [N m]."""

    mesh: np.ndarray
    normal: np.ndarray
    valid: np.ndarray
    ht: np.ndarray
    hr: np.ndarray


class MeshScratch(NamedTuple):
    """Per-thread scratch of the mesh contacts (T, K, ...): contact ``point`` [m], ``normal``,
    ``overlap`` [m], ``mesh``, ``tri``, history slot ``map``, ``ht`` [m], ``hr`` [N m]; and
    ``count`` (T,) the number of mesh contacts of each thread's spheres at the last step."""

    point: np.ndarray
    normal: np.ndarray
    overlap: np.ndarray
    mesh: np.ndarray
    tri: np.ndarray
    map: np.ndarray
    ht: np.ndarray
    hr: np.ndarray
    count: np.ndarray


class Sensors(NamedTuple):
    """Wall force sensors (walls: planes then meshes).

    ``wall_part`` (T, W, 6) each thread's force [N] and torque [N m] on each wall at this
    step; ``wall_last`` (W, 6) their sum; ``wall_acc`` (W, 6) the sum over the current
    sampling interval; ``every`` steps per sample; ``samples`` (ns_max, W, 6) the averages;
    ``sample_step`` (ns_max,) the step each sample ends at.
    """

    wall_part: np.ndarray
    wall_last: np.ndarray
    wall_acc: np.ndarray
    every: int
    samples: np.ndarray
    sample_step: np.ndarray


class Work(NamedTuple):
    """Work arrays kept between calls: ``row_of_uid`` (uid max + 1,) list row of each uid;
    ``bounds`` (T + 1,) first list row of each thread; ``fbuf, tbuf`` (T, n, 3) per-thread
    force [N] and torque [N m] buffers (zero between steps)."""

    row_of_uid: np.ndarray
    bounds: np.ndarray
    fbuf: np.ndarray
    tbuf: np.ndarray


class RunControl(NamedTuple):
    """What one call of the compiled loop runs.

    ``nsteps`` steps at most, the first being step ``step0 + 1``; ``dt`` [s]; ``gravity``
    (3,) [m/s^2]; the domain ``lo, hi`` (3,) [m] with ``periodic`` (3,) axes; ``skin`` of
    the neighbour lists [m]; ``threads`` work chunks T (they fix the summation order);
    ``rigid`` clumps present; ``use_hr`` an epsd pair present; ``flags`` (``_kernels.N_FLAGS``,)
    the persistent run flags (``_kernels.F_*``); ``err_out`` (3,) step, sphere, error kind.
    """

    nsteps: int
    step0: int
    dt: float
    gravity: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    periodic: np.ndarray
    skin: float
    threads: int
    rigid: bool
    use_hr: bool
    flags: np.ndarray
    err_out: np.ndarray


class ChunkResult(NamedTuple):
    """What one call of the compiled loop returns: ``status`` (``_kernels.STATUS_*``), the
    ``steps_done``, the ``n_samples`` of sensor samples written, the neighbour list in use
    (``current``) and the ``spare`` one, and the mesh candidate lists ``cand_off, cand_tri``."""

    status: int
    steps_done: int
    n_samples: int
    current: NeighbourList
    spare: NeighbourList
    cand_off: np.ndarray
    cand_tri: np.ndarray


class Domain(NamedTuple):
    """The simulation box: ``lo, hi`` (3,) corners [m], ``periodic`` (3,) axes, ``length``
    (3,) = hi - lo [m] and its inverse ``inv_length`` [1/m] (minimum-image distances)."""

    lo: np.ndarray
    hi: np.ndarray
    periodic: np.ndarray
    length: np.ndarray
    inv_length: np.ndarray


class PairFactors(NamedTuple):
    """Per-material-pair factors derived once per call (``_kernels.pair_tables``): ``c_n``
    normal damping prefactor and ``ratio_t`` tangential-to-normal damping ratio (Tsuji,
    Tanaka and Ishida, Powder Technol. 71, 1992, as in EDEM's Hertz-Mindlin model);
    ``mu_cdt`` rolling friction of the pairs with the constant directional torque model
    (0 otherwise); ``other`` pairs with another rolling model; ``any_other`` any such pair."""

    c_n: np.ndarray
    ratio_t: np.ndarray
    mu_cdt: np.ndarray
    other: np.ndarray
    any_other: bool


class PairScratch(NamedTuple):
    """Per-thread scratch of the blocked pair and plane loops (``_kernels.pair_scratch``):
    gathered inputs ``xs`` (T, PAIR_IN * PAIR_BLOCK), results ``ys`` (T, PAIR_OUT *
    PAIR_BLOCK), contact indices ``idx`` (T, 4 * PAIR_BLOCK) and ``touched`` (T, 2), the
    sphere range each thread's force buffer was written in."""

    xs: np.ndarray
    ys: np.ndarray
    idx: np.ndarray
    touched: np.ndarray
