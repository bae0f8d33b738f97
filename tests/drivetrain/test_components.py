"""Motor envelope and loss map, inverter, engine, pump; bad vehicle files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from wheelloader.drivetrain import TractionMotor, load_vehicle
from wheelloader.drivetrain.vehicle import bundled_vehicle_path
from wheelloader.errors import InputError


def _motor():
    return TractionMotor(peak_torque=5000.0, rated_power=200e3, max_speed=250.0, copper_loss_fraction=0.04,
                         speed_loss_fraction=0.02, constant_loss_fraction=0.005)


def test_envelope_constant_torque_then_constant_power():
    m = _motor()
    assert m.base_speed == pytest.approx(40.0)
    assert m.max_torque(10.0) == pytest.approx(5000.0)
    assert m.max_torque(-30.0) == pytest.approx(5000.0)
    assert m.max_torque(100.0) == pytest.approx(200e3 / 100.0)
    assert m.max_torque(200.0) * 200.0 == pytest.approx(200e3)
    assert m.max_torque(1.05 * 250.0 + 1.0) == 0.0


def test_loss_model_and_efficiency_map():
    m = _motor()
    T, w = 3000.0, 60.0
    cu = 0.04 * 200e3 * (T / 5000.0) ** 2
    fe = 0.02 * 200e3 * w / 250.0
    c0 = 0.005 * 200e3
    assert m.electrical_power(T, w) == pytest.approx(T * w + cu + fe + c0, rel=1e-12)
    assert m.efficiency(T, w) == pytest.approx(T * w / (T * w + cu + fe + c0), rel=1e-12)
    # generating: electrical = mechanical - losses in magnitude
    assert m.efficiency(-T, w) == pytest.approx((T * w - cu - fe - c0) / (T * w), rel=1e-12)
    speeds, torques, eta = m.efficiency_map(20, 20)
    assert np.nanmax(eta) < 1.0 and np.nanmin(eta) > 0.0
    # outside the envelope there is no efficiency
    assert np.isnan(eta[-1, -1])


def test_rerating_keeps_loss_fractions_and_rejects_impossible_corners():
    m = _motor().scaled(8000.0, 300e3)
    assert m.copper_loss_fraction == 0.04 and m.peak_torque == 8000.0
    with pytest.raises(InputError, match="base speed"):
        _motor().scaled(100.0, 300e3)     # base speed 3000 rad/s > max speed


def test_inverter_engine_pump(vehicle):
    inv = vehicle.inverter
    assert inv.dc_power(1000.0) == pytest.approx(1000.0 / inv.efficiency)
    assert inv.dc_power(-1000.0) == pytest.approx(-1000.0 * inv.efficiency)
    eng = vehicle.engine
    # the bundled genset is sized as XCMG's 1050 hp diesel-electric loader scaled by 35 t / 26 t
    # (REFERENCES.md, Machines; 1 hp = 745.7 W)
    assert eng.max_power() == pytest.approx(1050 * 745.7 * 35 / 26, rel=1e-3)
    # halfway between the tabulated 1300 rpm (6700 N m) and 1600 rpm (6300 N m)
    assert eng.max_torque(1450.0) == pytest.approx(6500.0, rel=1e-12)
    assert eng.max_power(1450.0) == pytest.approx(6500.0 * 1450.0 * 2 * math.pi / 60, rel=1e-12)
    pump = vehicle.pump
    p = pump.lift_power(35000.0, 4.0, 10.0)
    assert p == pytest.approx((35000.0 + pump.working_device_mass) * 9.81 * 4.0 / 10.0
                              / (pump.hydraulic_efficiency * pump.motor_efficiency), rel=1e-12)
    with pytest.raises(InputError, match="pump motor is rated"):
        pump.lift_power(35000.0, 6.0, 0.5)


def test_every_bundled_value_has_a_source_or_is_marked_designed(vehicle):
    def leaves(d, prefix=""):
        for k, v in d.items():
            if isinstance(v, dict):
                yield from leaves(v, f"{prefix}{k}.")
            else:
                yield f"{prefix}{k}"

    data = vehicle.model_dump(exclude={"sources"})
    missing = [p for p in leaves(data) if p not in vehicle.sources]
    assert missing == []
    assert all(s.startswith(("source:", "designed")) for s in vehicle.sources.values())


def _write_modified(tmp_path: Path, data: dict | None = None, **changes) -> Path:
    """``data`` (default: the bundled vehicle written out in full, every field given, no loader
    class) with ``changes`` (dotted paths) applied, written to a YAML file."""
    if data is None:
        data = load_vehicle("35t").model_dump(mode="json")
        data["machine"] = None
    for key, value in changes.items():
        node = data
        *parents, leaf = key.split(".")
        for p in parents:
            node = node[p]
        node[leaf] = value
    path = tmp_path / "vehicle.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("change, message", [
    ({"empty_mass": -1000.0}, "empty_mass"),
    ({"rated_payload": -5.0}, "rated_payload"),
    ({"cog_behind_front_axle": 7.0}, "behind the rear axle"),
    ({"front_motor.peak_torque": 0.0}, "front_motor.peak_torque"),
    ({"cog_behind_front_axle": -0.5}, "cog_behind_front_axle"),
    ({"ground": "ice"}, "ground = 'ice'"),
    ({"shovel_point_ahead_of_front_axle": 0.1}, "shovel_point_ahead_of_front_axle"),
    ({"front_motor.max_speed": 1.0}, "front_motor.max_speed"),
    ({"engine.operating_speed_rpm": 3000.0}, "engine.operating_speed_rpm"),
])
def test_bad_vehicle_files_give_one_clear_error(tmp_path, change, message):
    path = _write_modified(tmp_path, **change)
    with pytest.raises(InputError, match=message) as err:
        load_vehicle(path)
    text = str(err.value)
    assert "\n" not in text and str(path) in text
    assert len(text) < 200 + len(str(path))  # the field and its value, not the whole vehicle


def test_the_drivetrain_and_the_bucket_catalog_see_one_35t_machine():
    """The bundled drivetrain is defined on the catalog's 35 t class: masses, wheelbase, centre
    of gravity, tyre radius and the bucket's B and L1 are the class's own values, and the
    payload sits at the bucket's heaped-load centroid in the carry pose."""
    from wheelloader.bucket import load_class

    machine = load_class("35t")
    v = load_vehicle("35t")
    assert v.machine == "35t"
    assert v.empty_mass == machine.vehicle.operating_weight
    assert v.rated_payload == machine.vehicle.rated_load
    assert v.wheelbase == machine.vehicle.wheelbase
    assert (-v.cog_behind_front_axle, v.cog_height) == tuple(machine.vehicle.cg)
    assert v.tyre.rolling_radius == machine.vehicle.tyre_rolling_radius
    assert (v.bucket_width, v.bucket_depth) == (machine.bucket_width, machine.bucket_depth)
    pose = machine.linkage.solve(machine.carry_lift_stroke, machine.linkage.stroke_limits[1])
    centroid = pose.bucket_point(machine.bucket.load_centroid)
    assert (v.payload_ahead_of_front_axle, v.payload_height) == pytest.approx(tuple(centroid), abs=1e-12)
    # the shovel point lies on the bucket, between its hinge pin and its cutting edge
    dig = machine.linkage.solve(*machine.dig_strokes)
    edge = dig.bucket_point(machine.bucket.cutting_edge)
    assert dig.hinge[0] < v.shovel_point_ahead_of_front_axle < edge[0]


def test_one_gravity_constant():
    from wheelloader import constants
    from wheelloader.bucket import linkage
    from wheelloader.drivetrain import vehicle
    from wheelloader.shovel.liggghts import LiggghtsCase

    assert linkage.GRAVITY is constants.GRAVITY and vehicle.GRAVITY is constants.GRAVITY
    assert LiggghtsCase.__dataclass_fields__["gravity"].default == (0.0, 0.0, -constants.GRAVITY)


@pytest.mark.parametrize("change, message", [
    ({"wheelbase": 6.2}, "wheelbase = 6.2: contradicts machine '35t'"),
    ({"tyre.rolling_radius": 1.5}, "tyre.rolling_radius = 1.5: contradicts machine '35t'"),
    ({"machine": "36t"}, "machine = '36t': not a loader class"),
])
def test_a_vehicle_on_a_loader_class_refuses_figures_that_contradict_it(tmp_path, change, message):
    path = _write_modified(tmp_path, yaml.safe_load(bundled_vehicle_path("35t").read_text()), **change)
    with pytest.raises(InputError, match=message) as err:
        load_vehicle(path)
    assert "\n" not in str(err.value) and len(str(err.value)) < 250 + len(str(path))
