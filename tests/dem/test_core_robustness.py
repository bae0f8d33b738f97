"""Checkpoint/restart identity, failure detection, removal, periodic wrap and bad-input checks."""

from __future__ import annotations

import numpy as np
import pytest

from wheelloader import dem
from wheelloader.errors import InputError, SimulationError

R = 0.005


def _mixed_bed(glass, threads=1):
    sim = dem.Simulation(
        dem.Box((0, 0, -0.01), (0.06, 0.06, 0.2), periodic=(True, False, False)),
        dt=2e-5,
        threads=threads,
        sensor_every=7,
        sort_every=2,
    )
    sim.set_interaction(
        glass,
        glass,
        dem.Interaction(0.5, 0.5, rolling_friction=0.1, rolling_model="epsd", rolling_damping=0.3),
    )
    rng = np.random.default_rng(5)
    g = np.stack(np.meshgrid(np.arange(5), np.arange(5), np.arange(4), indexing="ij"), -1).reshape(-1, 3)
    pos = (g + 0.5) * 0.012 + rng.uniform(-5e-4, 5e-4, g.shape)
    sim.add_spheres(pos[:60], R, glass, velocities=rng.normal(0, 0.2, (60, 3)))
    tpl = dem.ClumpTemplate([[0, 0, 0], [0.004, 0, 0]], [0.004, 0.003])
    sim.add_clumps(tpl, pos[60:] + [0, 0, 0.0], glass, orientations=rng.normal(size=(40, 4)))
    sim.add_plane((0, 0, 0), (0, 0, 1), glass, name="floor")
    sim.add_plane((0, 0.0, 0), (0, 1, 0), glass, name="y0")
    sim.add_plane((0, 0.06, 0), (0, -1, 0), glass, name="y1")
    return sim


def test_checkpoint_split_run_is_bit_identical(glass, tmp_path):
    ref = _mixed_bed(glass)
    ref.step(1500)
    split = _mixed_bed(glass)
    split.step(700)
    path = split.save(tmp_path / "state.h5")
    resumed = dem.Simulation.load(path)
    resumed.step(800)
    assert ref.neighbour_rebuilds > 3
    assert resumed.step_count == ref.step_count and resumed.time == ref.time
    for name in ("positions", "velocities", "angular_velocities", "orientations"):
        assert np.array_equal(getattr(resumed.particles, name), getattr(ref.particles, name)), name
    a, b = ref.planes[0].history, resumed.planes[0].history
    assert np.array_equal(a.time, b.time) and np.array_equal(a.force, b.force)
    assert resumed.interaction(glass, glass) == ref.interaction(glass, glass)


def test_runs_are_deterministic_with_two_threads(glass, lattice):
    def run():
        sim = dem.Simulation(dem.Box((0, 0, -0.01), (0.2, 0.2, 0.2)), dt=2e-5, threads=2)
        sim.set_interaction(
            glass, glass, dem.Interaction(0.5, 0.5, rolling_friction=0.1, rolling_model="cdt")
        )
        sim.add_spheres(lattice((0, 0, 0), (0.2, 0.2, 0.2), 2.2 * R, 2200, 0.1 * R), R, glass)
        sim.add_plane((0, 0, 0), (0, 0, 1), glass, name="floor")
        sim.step(300)
        return sim.particles.positions, sim.planes[0].force

    (p1, f1), (p2, f2) = run(), run()
    assert np.array_equal(p1, p2) and np.array_equal(f1, f2)


def test_too_large_move_stops_with_checkpoint(glass, tmp_path):
    sim = dem.Simulation(dem.Box((-1, -1, -1), (1, 1, 1)), gravity=(0, 0, 0), threads=1, failure_dir=tmp_path)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    ids = sim.add_spheres([[0, 0, 0], [0.5, 0, 0]], R, glass, velocities=[[0, 0, 0], [0, 0, 100.0]])
    sim.dt = 1e-4  # 100 m/s x 1e-4 s = 10 mm > radius
    with pytest.raises(SimulationError) as info:
        sim.step(10)
    err = info.value
    assert err.step == 0 and err.particle == ids[1]
    assert "more than its radius" in str(err)
    restored = dem.Simulation.load(err.checkpoint)
    assert len(restored.particles) == 2


def test_non_finite_velocity_is_reported(glass, tmp_path):
    sim = dem.Simulation(dem.Box((-1, -1, -1), (1, 1, 1)), gravity=(0, 0, 0), threads=1, failure_dir=None)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    sim.add_spheres([[0, 0, 0]], R, glass)
    sim.dt = 1e-5
    sim.step(3)
    sim._s["vel"][0, 0] = np.inf  # a corrupted state, as after a numerical blow-up
    with pytest.raises(SimulationError, match="non-finite") as info:
        sim.step(5)
    assert info.value.step == 3 and info.value.checkpoint is None


def test_particles_leaving_the_box_are_removed_and_counted(glass):
    sim = dem.Simulation(dem.Box((0, 0, 0), (0.1, 0.1, 0.1)), gravity=(0, 0, 0), dt=1e-4, threads=1)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    ids = sim.add_spheres(
        [[0.05, 0.05, 0.05], [0.09, 0.05, 0.05], [0.02, 0.05, 0.05]],
        R,
        glass,
        velocities=[[0, 0, 0], [2.0, 0, 0], [0, 0, 0]],
    )
    sim.step(500)  # 0.05 s at 2 m/s: the second sphere is 0.1 m away
    assert sim.removed_count == 1
    assert sim.particles.ids.tolist() == [ids[0], ids[2]]
    assert sim.particles.positions[1] == pytest.approx([0.02, 0.05, 0.05])


def test_periodic_axis_wraps_and_collides_across_the_boundary(glass):
    sim = dem.Simulation(
        dem.Box((0, 0, 0), (0.1, 0.1, 0.1), periodic=(True, False, False)),
        gravity=(0, 0, 0),
        dt=2e-6,
        threads=1,
    )
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.0))
    sim.add_spheres(
        [[0.0055, 0.05, 0.05], [0.0945, 0.05, 0.05]], R, glass, velocities=[[-1, 0, 0], [1, 0, 0]]
    )
    sim.step(3000)
    v = sim.particles.velocities[:, 0]
    assert v == pytest.approx([0.5, -0.5], rel=0.02)  # they met through the periodic boundary
    assert np.all((sim.particles.positions[:, 0] >= 0) & (sim.particles.positions[:, 0] < 0.1))
    assert sim.removed_count == 0


def test_progress_run_reaches_the_requested_time(glass):
    sim = dem.Simulation(dem.Box((-1, -1, -1), (1, 1, 1)), threads=1, dt=1e-4)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    sim.add_spheres([[0, 0, 0]], R, glass)
    sim.run(0.05, progress=True)
    assert sim.step_count == 500
    assert sim.particles.velocities[0, 2] == pytest.approx(-9.81 * 0.05, rel=1e-9)
    assert sim.reporters == []  # the progress bar is attached for the run only


def test_progress_bar_is_a_reporter_and_leaves_the_run_bit_identical(glass):
    """Truth: the compiled loop gives the same bits however a run is cut into pieces."""
    from wheelloader.dem.reporters import ProgressReporter, Reporter

    runs = []
    for progress in (False, True):
        sim = _mixed_bed(glass)
        sim.run(0.02, progress=progress)
        runs.append((sim.step_count, sim.particles.positions, sim.walls[0].history.force))
    assert runs[0][0] == runs[1][0] == 1000
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    np.testing.assert_array_equal(runs[0][2], runs[1][2])
    # attached by hand, as OpenMM's simulation.reporters: it reports where the loop stops for it
    sim = _mixed_bed(glass)
    bar = ProgressReporter(600, sim.time, sim.time + 600 * sim.dt, first_step=0)
    bar.every_steps = 150
    assert isinstance(bar, Reporter)
    seen = []
    bar.write = lambda s: seen.append(s.step_count)
    sim.reporters.append(bar)
    sim.step(600)
    assert seen == [0, 150, 300, 450, 600]


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(positions=[[0, 0, 0]], radii=-0.01), "radii"),
        (dict(positions=[[0, 0, 0]], radii=0.0), "radii"),
        (dict(positions=[[np.nan, 0, 0]], radii=0.01), "positions"),
        (dict(positions=[[0, 0, 0], [0.015, 0, 0]], radii=0.01), "overlap"),
        (dict(positions=[[0, 0, 0]], radii=0.01, velocities=[[0, 0]]), "velocities"),
    ],
)
def test_add_spheres_rejects_bad_input(glass, kwargs, field):
    sim = dem.Simulation(dem.Box((-1, -1, -1), (1, 1, 1)))
    with pytest.raises(InputError, match=field):
        sim.add_spheres(material=glass, **kwargs)


def test_other_bad_input(glass):
    with pytest.raises(InputError, match="hi"):
        dem.Box((0, 0, 0), (1, -1, 1))
    sim = dem.Simulation(dem.Box((0, 0, 0), (1, 1, 1)))
    sim.add_spheres([[0.5, 0.5, 0.5]], 0.01, glass)
    with pytest.raises(InputError, match="interaction"):
        sim.step(1)  # no interaction defined for glass-glass
    with pytest.raises(InputError, match="normal"):
        sim.add_plane((0, 0, 0), (0, 0, 0), glass)
    with pytest.raises(InputError, match="dt"):
        sim.dt = -1.0
    with pytest.raises(InputError, match="duration"):
        sim.run(float("nan"))
    with pytest.raises(InputError, match="path"):
        dem.Simulation.load("does/not/exist.h5")
    per = dem.Simulation(dem.Box((0, 0, 0), (0.1, 0.1, 0.1), periodic=(True, False, False)))
    with pytest.raises(InputError, match="overlap"):  # overlapping through the periodic boundary
        per.add_spheres([[0.004, 0.05, 0.05], [0.096, 0.05, 0.05]], R, glass)
    narrow = dem.Simulation(dem.Box((0, 0, 0), (0.02, 1, 1), periodic=(True, False, False)))
    narrow.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    narrow.add_spheres([[0.01, 0.5, 0.5]], 0.005, glass)
    with pytest.raises(InputError, match="periodic axis"):
        narrow.step(1)


@pytest.mark.parametrize("key,index,value", [
    ("pos", (0, 2), np.nan),  # a position moves by a finite step: only its own check sees it
    ("pos", (0, 0), np.inf),
    ("omg", (0, 1), np.nan),
    ("force", (0, 2), np.nan),  # enters the velocity at the next half kick
])
def test_non_finite_sphere_state_is_reported(glass, key, index, value):
    sim = dem.Simulation(dem.Box((-1, -1, -1), (1, 1, 1)), gravity=(0, 0, 0), threads=1, failure_dir=None)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    sim.add_spheres([[0, 0, 0], [0.5, 0, 0]], R, glass)
    sim.dt = 1e-5
    sim.step(3)
    sim._s[key][index] = value
    with pytest.raises(SimulationError, match="non-finite") as info:
        sim.step(5)
    assert info.value.step == 3 and info.value.particle == sim.particles.ids[0]


@pytest.mark.parametrize("key,index", [("pos", (0, 1)), ("q", (0, 0)), ("L", (0, 2))])
def test_non_finite_clump_state_is_reported(glass, key, index):
    sim = dem.Simulation(dem.Box((-1, -1, -1), (1, 1, 1)), gravity=(0, 0, 0), threads=1, failure_dir=None)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    tpl = dem.ClumpTemplate([[0, 0, 0], [0.004, 0, 0]], [0.004, 0.003])
    sim.add_clumps(tpl, [[0, 0, 0], [0.5, 0, 0]], glass)
    sim.dt = 1e-5
    sim.step(3)
    sim._b[key][index] = np.nan
    with pytest.raises(SimulationError, match="non-finite") as info:
        sim.step(5)
    assert info.value.step in (3, 4)


def test_failure_checkpoint_goes_to_the_runs_folder_not_the_cwd(glass, tmp_path, monkeypatch):
    from wheelloader.outputs import failure_checkpoints_in

    monkeypatch.chdir(tmp_path)
    sim = dem.Simulation(dem.Box((-1, -1, -1), (1, 1, 1)), gravity=(0, 0, 0), threads=1)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    sim.add_spheres([[0, 0, 0]], R, glass)
    sim.dt = 1e-5
    sim._s["vel"][0, 0] = np.nan
    with failure_checkpoints_in(tmp_path / "out"), pytest.raises(SimulationError) as info:
        sim.step(2)
    assert info.value.checkpoint == str(tmp_path / "out" / "dem_failure_step0.h5")
    assert (tmp_path / "out" / "dem_failure_step0.h5").is_file()
    assert not list(tmp_path.glob("*.h5"))  # nothing in the current directory


def test_a_file_that_is_not_hdf5_is_refused_as_a_checkpoint(tmp_path):
    path = tmp_path / "state.h5"
    path.write_text("positions,velocities\n1,2\n")
    with pytest.raises(InputError, match="is not HDF5") as info:
        dem.Simulation.load(path)
    assert str(path) in str(info.value)
