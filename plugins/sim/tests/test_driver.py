"""The sim driver seen from the control loop, and the trajectory picture."""
from __future__ import annotations

import dataclasses

import pytest

from executive.errors import DriverError, SourceErrors
from executive.ports import PortError
from executive import SimulatedDriver
from executive.robot import Geometry, SensorFrame
from plugins.sim.driver import SimDriver
from plugins.sim.world import SimModel


def test_settings_declare_every_model_setting():
    settings = {s.name: s for s in SimDriver.SETTINGS}
    for f in dataclasses.fields(SimModel):
        assert settings[f.name].default == f.default and settings[f.name].description
    assert settings["seed"].default == 1 and settings["field"].default.endswith("default.yaml")
    assert settings["us_period_s"].unit == "s" and settings["drive_max_dps"].unit == "deg/s"
    with pytest.raises(PortError):
        SimDriver(slip_sigma=-1.0)
    with pytest.raises(PortError):
        SimDriver(slip_sigmaa=0.1)


def test_loop_interface():
    d = SimDriver(seed=4, slip_sigma=0.0)
    assert isinstance(d, SimulatedDriver) and d.ROLE == "driver" and d.NAME == "sim"
    assert d.true_pose() is None and d.drain_events() == []
    d.stop_all()                                      # safe before start
    d.start()
    frame = d.read()
    assert isinstance(frame, SensorFrame) and frame.t == 0.0
    assert set(frame.tacho_deg) == {"left", "right", "m1", "m2"} and set(frame.colour) == {"left", "right"}
    start = d.true_pose()
    d.command({"left": 300, "right": 300})
    for _ in range(50):
        d.advance(0.02)
    frame = d.read()
    assert frame.t == pytest.approx(1.0)
    assert frame.tacho_deg["left"] > 250 and frame.tacho_deg["m1"] == 0
    assert d.true_pose() != start
    d.stop_all()
    d.stop_all()
    d.advance(0.5)
    assert d.world.motor_speed_dps("left") == 0.0
    with pytest.raises(DriverError, match="no motor 'lift'"):
        d.command({"lift": 10})
    assert d.stats().keys() == {"shots", "hits", "collisions", "world"}
    assert d.stats()["world"]["start_corner"] == d.field.start_corner
    assert d.map_hints() == {"start_corner": 0, "field_size": [12, 12], "targets": [[9.5, 9.5]], "balls": 5,
                             "target": [9.5, 9.5]}


def test_geometry_comes_from_the_robot():
    class FakeRobot:
        geometry = Geometry(ultrasonic_offset_cm=3.0)

    d = SimDriver()
    d.bind(FakeRobot())
    d.start()
    assert d.world.geometry.ultrasonic_offset_cm == 3.0


def test_field_setting_and_errors(tmp_path):
    d = SimDriver(field="missions/fields/corner2.yaml")      # found in the repository
    d.start()
    assert d.map_hints()["start_corner"] == 2
    bad = tmp_path / "bad.yaml"
    bad.write_text("field:\n  start_corner: 7\n")
    with pytest.raises(SourceErrors, match=r"bad.yaml:2:17: .*start_corner"):
        SimDriver(field=str(bad)).start()


def test_write_outputs_draws_the_trajectory(tmp_path):
    d = SimDriver(field="missions/fields/default.yaml", seed=2)
    d.start()
    history = {"true": [], "est": [], "title": "test run"}
    d.command({"left": 400, "right": 380})
    for _ in range(200):
        d.advance(0.02)
        p = d.true_pose()
        history["true"].append([d.world.time, p.x_cm, p.y_cm, p.theta_deg])
        history["est"].append([d.world.time, p.x_cm + 2, p.y_cm - 1, p.theta_deg])
    d.world.collisions.append({"x": 100.0, "y": 0.0})
    history["shots"] = [{"from": [100, 100], "landed": [200, 150], "hit": True},
                        {"from": [100, 100], "landed": [220, 120], "hit": False}]
    paths = d.write_outputs(str(tmp_path / "out"), history)
    assert paths == [str(tmp_path / "out" / "trajectory.png")]
    import matplotlib.image as mpimg
    img = mpimg.imread(paths[0])
    assert 850 <= img.shape[0] <= 950 and 850 <= img.shape[1] <= 950


def test_register_adds_the_driver_and_the_field_kind():
    from executive.registry import Registry
    from plugins.sim import register
    from plugins.sim.tests.helpers import FIELDS

    reg = Registry()
    register(reg)
    assert reg.module_class("driver", "sim") is SimDriver
    kind = reg.config_kinds["field"]
    assert kind.top_key == "field" and kind.check(str(FIELDS / "default.yaml")) == []


def test_a_small_path_gets_a_zoomed_inset(tmp_path, monkeypatch):
    import matplotlib.image as mpimg

    from plugins.sim import plot
    from plugins.sim.field import load_field
    from plugins.sim.tests.helpers import FIELDS

    field = load_field(str(FIELDS / "clear.yaml"))   # the default field less its cylinder on the bottom row
    rows = [[0.1 * k, 15 + 0.2 * k, 15 + 0.1 * k, 10.0 * k] for k in range(40)]
    drawn = []
    real_inset = plot._inset_place

    def spy(ax, busy, focus):
        drawn.append(real_inset(ax, busy, focus))
        return drawn[-1]
    monkeypatch.setattr(plot, "_inset_place", spy)
    path = plot.plot_trajectory(str(tmp_path / "t.png"), field, {"true": rows, "est": rows})
    # the path is in corner 0; the inset avoids the target (upper right) and the cylinder (upper left)
    assert drawn == [[0.55, 0.03, plot.INSET_SIZE, plot.INSET_SIZE]]
    assert mpimg.imread(path).shape[0] >= 850
