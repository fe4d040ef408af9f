"""Ev3Driver, connection local, through ev3dev2 against the fake tree."""
import pytest

from executive.errors import DriverError
from plugins.ev3.brick_agent import DeviceError, Ev3Devices
from plugins.ev3.driver import Ev3Driver
from plugins.ev3.fakesys import FakeDevice, FakeSysfs, layout_for_ports
from plugins.ev3.fake_world import FakeWorld


def make(tmp_path, layout=None, world=None, **settings):
    world = world or FakeWorld(ultrasonic_cm=42, colour={"left": 47.6, "right": 15.2})
    fake = FakeSysfs(str(tmp_path / "sys"), layout if layout is not None else layout_for_ports(),
                     world=world)
    driver = Ev3Driver(connection="local", fake_sysfs=fake.root, **settings)
    return driver, fake, world


def test_commands_reach_the_world_and_readings_come_back_in_degrees_and_cm(tmp_path):
    driver, fake, world = make(tmp_path)
    driver.start()
    first = driver.read()
    assert first.tacho_deg == {"left": 0, "right": 0, "m1": 0, "m2": 0}
    assert first.ultrasonic_cm == pytest.approx(42.0)
    assert first.colour == {"left": 48.0, "right": 15.0}
    driver.command({"left": 180, "right": -90, "m1": 360})
    fake.sync(world, 0.5)
    assert world.speed == {"left": 180.0, "right": -90.0, "m1": 360.0, "m2": 0.0}
    world.us, world.colours["right"] = 17, 51.0
    fake.sync(world, 0.5)
    frame = driver.read()
    assert frame.tacho_deg == {"left": 180, "right": -90, "m1": 360, "m2": 0}
    assert frame.ultrasonic_cm == pytest.approx(17.0)
    assert frame.colour["right"] == 51.0
    assert frame.t >= first.t
    driver.close()


def test_a_motor_not_named_keeps_its_speed_and_zero_stops_it(tmp_path):
    driver, fake, world = make(tmp_path, stop_action="hold")
    driver.start()
    driver.command({"left": 200, "right": 200})
    fake.sync(world, 0.1)
    driver.command({"right": 0})
    fake.sync(world, 0.1)
    assert world.speed["left"] == 200.0 and world.speed["right"] == 0.0
    assert fake.attr("outD", "stop_action") == "hold" and fake.attr("outD", "state") == "holding"
    driver.stop_all()
    driver.stop_all()  # safe to repeat
    fake.sync(world, 0.1)
    assert all(v == 0.0 for v in world.speed.values())


def test_first_reading_is_the_zero(tmp_path):
    world = FakeWorld(tacho={"left": 1234, "right": -77})
    driver, fake, world = make(tmp_path, world=world)
    driver.start()
    assert driver.read().tacho_deg["left"] == 0
    driver.command({"left": 100})
    fake.sync(world, 0.3)
    assert driver.read().tacho_deg == {"left": 30, "right": 0, "m1": 0, "m2": 0}


def test_reversed_motor_negates_command_and_tachometer(tmp_path):
    driver, fake, world = make(tmp_path, reversed_motors=["left"])
    driver.start()
    driver.command({"left": 100, "right": 100})
    fake.sync(world, 1.0)
    assert world.speed["left"] == -100.0 and world.speed["right"] == 100.0
    assert driver.read().tacho_deg["left"] == 100


def test_speed_is_clamped_to_the_motor_maximum(tmp_path):
    driver, fake, world = make(tmp_path)
    driver.start()
    driver.command({"left": 5000, "m2": -5000})
    fake.sync(world, 0.1)
    assert world.speed["left"] == 1050.0 and world.speed["m2"] == -1560.0
    assert fake.errors == []


def test_sensor_mode_left_over_is_set_on_start(tmp_path):
    driver, fake, world = make(tmp_path)
    fake.set_mode("in1", "US-LISTEN")
    fake.set_mode("in3", "COL-COLOR")
    driver.start()
    fake.sync(world, 0.0)
    assert fake.attr("in1", "mode") == "US-DIST-CM" and fake.attr("in3", "mode") == "COL-REFLECT"
    assert driver.read().ultrasonic_cm == pytest.approx(42.0)


def test_wrong_or_missing_devices_give_a_clear_start_error(tmp_path):
    layout = layout_for_ports()
    layout["in1"] = FakeDevice("lego-ev3-color", "colour_left")   # colour where the US goes
    layout["outA"] = FakeDevice("lego-ev3-m-motor", "left")      # medium where a large goes
    del layout["in3"]                                              # nothing at all
    driver, _, _ = make(tmp_path, layout)
    with pytest.raises(DriverError) as err:
        driver.start()
    text = str(err.value)
    assert "port in1: expected an ultrasonic sensor (lego-ev3-us) for ultrasonic, found lego-ev3-color" in text
    assert "port outA: expected a large motor (lego-ev3-l-motor) for left, found lego-ev3-m-motor" in text
    assert "port in3: expected a colour sensor (lego-ev3-color) for colour_right, found nothing" in text
    assert "in2" not in text and "outD" not in text


def test_a_port_set_to_empty_is_not_fitted(tmp_path):
    layout = layout_for_ports()
    del layout["in1"], layout["outC"]
    driver, fake, world = make(tmp_path, layout, ultrasonic="", m2="")
    driver.start()
    frame = driver.read()
    assert frame.ultrasonic_cm is None and "m2" not in frame.tacho_deg
    driver.command({"m2": 300})   # no launcher motor here: nothing to do
    fake.sync(world, 0.1)
    assert world.speed["m2"] == 0.0


def test_bad_settings_are_refused():
    with pytest.raises(DriverError, match="connection"):
        Ev3Driver(connection="usb")
    with pytest.raises(DriverError, match="reversed_motors"):
        Ev3Driver(reversed_motors=["wheel"])
    with pytest.raises(DriverError, match="fake_sysfs applies to connection: local"):
        Ev3Driver(connection="agent", fake_sysfs="/tmp")
    with pytest.raises(DeviceError, match="configured for both"):
        Ev3Devices({"left": "outA", "right": "outA"}).open()


def test_unknown_motor_name_is_an_error(tmp_path):
    driver, _, _ = make(tmp_path)
    driver.start()
    with pytest.raises(DriverError, match="unknown motor"):
        driver.command({"launcher": 10})
