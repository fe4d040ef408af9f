"""The fake sysfs tree, read and written by the real ev3dev2 classes."""
import os
import stat

os.environ.setdefault("FAKE_SYS", "1")  # before ev3dev2's first import

import ev3dev2  # noqa: E402
import pytest  # noqa: E402
from ev3dev2.motor import LargeMotor, MediumMotor  # noqa: E402
from ev3dev2.sensor.lego import ColorSensor, UltrasonicSensor  # noqa: E402

from plugins.ev3.fakesys import (FakeDevice, FakeSysfs, decode_command,  # noqa: E402
                                 layout_for_ports)
from plugins.ev3.fake_world import FakeWorld  # noqa: E402


@pytest.fixture
def tree(tmp_path, monkeypatch):
    world = FakeWorld(ultrasonic_cm=37, colour={"left": 48.3, "right": 12.6})
    fake = FakeSysfs(str(tmp_path / "sys"), world=world)
    # ev3dev2 reads the root when a device is looked up, not at import
    monkeypatch.setattr(ev3dev2.Device, "DEVICE_ROOT_PATH", fake.root)
    return fake, world


def test_permission_bits_give_ev3dev2_the_right_open_modes(tree):
    fake, _ = tree
    motor = LargeMotor(address="outA")
    group = lambda name: stat.S_IMODE(os.stat(os.path.join(motor._path, name)).st_mode) & 0o070
    assert group("position") == 0o060 and group("speed_sp") == 0o060   # read-write
    assert group("command") == 0o020                                     # write-only
    assert group("max_speed") == 0o040 and group("state") == 0o040       # read-only
    # ev3dev2's own choice from those bits
    assert motor._attribute_file_open("command").mode == "wb"
    assert motor._attribute_file_open("speed_sp").mode == "rb+"
    assert motor._attribute_file_open("speed").mode == "rb"


def test_motors_are_found_by_port_and_type(tree):
    large = LargeMotor(address="outA")
    medium = MediumMotor(address="outB")
    assert large.address == "ev3-ports:outA" and large.driver_name == "lego-ev3-l-motor"
    assert (large.max_speed, large.count_per_rot) == (1050, 360)
    assert medium.max_speed == 1560 and medium.driver_name == "lego-ev3-m-motor"
    assert "run-forever" in large.commands and set(large.stop_actions) == {"coast", "brake", "hold"}
    with pytest.raises(ev3dev2.DeviceNotFound):
        LargeMotor(address="outB")  # a medium motor is there


def test_run_forever_moves_the_world_and_position_follows(tree):
    fake, world = tree
    motor = LargeMotor(address="outA")
    motor.run_forever(speed_sp=500)
    fake.sync(world, 0.1)
    assert world.speed["left"] == 500.0
    assert motor.position == 50 and motor.speed == 500
    assert motor.state == ["running"]
    fake.sync(world, 0.2)
    assert motor.position == 150


def test_a_shorter_speed_after_a_longer_one_is_read_exactly(tree):
    # ev3dev2 does not truncate: "-50" lands on "1000"
    fake, world = tree
    motor = LargeMotor(address="outD")
    motor.run_forever(speed_sp=1000)
    fake.sync(world, 0.1)
    motor.run_forever(speed_sp=-50)
    fake.sync(world, 0.1)
    assert world.speed["right"] == -50.0
    assert motor.speed_sp == -50
    assert motor.position == 100 - 5


def test_speed_sp_waits_for_the_next_run_command_like_the_kernel(tree):
    fake, world = tree
    motor = LargeMotor(address="outA")
    motor.run_forever(speed_sp=300)
    fake.sync(world, 0.1)
    motor.speed_sp = 600
    fake.sync(world, 0.1)
    assert world.speed["left"] == 300.0
    motor.run_forever()
    fake.sync(world, 0.1)
    assert world.speed["left"] == 600.0


def test_stop_and_two_commands_between_syncs(tree):
    fake, world = tree
    motor = MediumMotor(address="outB")
    motor.run_forever(speed_sp=700)
    motor.stop()          # "stop" over "run-forever" in the same tick
    fake.sync(world, 0.1)
    assert world.speed["m1"] == 0.0 and motor.state == []
    motor.stop_action = "hold"
    motor.run_forever(speed_sp=-200)
    fake.sync(world, 0.1)
    assert world.speed["m1"] == -200.0 and motor.position == -20
    motor.stop()
    fake.sync(world, 0.1)
    assert world.speed["m1"] == 0.0 and motor.state == ["holding"] and motor.stop_action == "hold"


def test_decode_command_takes_the_last_write():
    assert decode_command("stopforever") == "stop"
    assert decode_command("run-forever") == "run-forever"
    assert decode_command("resetforever") == "reset"
    assert decode_command("           ") is None


def test_position_write_and_inversed_polarity(tree):
    fake, world = tree
    motor = LargeMotor(address="outA")
    motor.run_forever(speed_sp=100)
    fake.sync(world, 1.0)
    assert motor.position == 100
    motor.position = 0
    fake.sync(world, 0.5)
    assert motor.position == 50
    motor.polarity = "inversed"
    motor.run_forever(speed_sp=100)
    fake.sync(world, 0.5)
    # inversed: the shaft turns the other way, the count still rises
    assert world.speed["left"] == -100.0
    assert motor.position == 100


def test_ultrasonic_distance_in_centimetres(tree):
    fake, world = tree
    us = UltrasonicSensor(address="in1")
    assert us.mode == "US-DIST-CM" and us.decimals == 1
    assert us.value(0) == 370            # tenths of a centimetre
    assert us.distance_centimeters == pytest.approx(37.0)
    world.us = 400                       # beyond the sensor's range
    fake.sync(world, 0.0)
    assert us.distance_centimeters == pytest.approx(255.0)


def test_colour_reflected_light_and_mode_change(tree):
    fake, world = tree
    left, right = ColorSensor(address="in2"), ColorSensor(address="in3")
    assert left.reflected_light_intensity == 48   # 48.3 rounded to the kernel's integer
    assert right.reflected_light_intensity == 13
    left.mode = "COL-COLOR"
    fake.sync(world, 0.0)
    assert left.mode == "COL-COLOR" and fake.attr("in2", "units") == "col"
    assert left.color == ColorSensor.COLOR_WHITE
    right.color                          # writes the mode; the value changes at the next tick
    fake.sync(world, 0.0)
    assert right.mode == "COL-COLOR" and right.color == ColorSensor.COLOR_BLACK
    left.mode = "COL-REFLECT"
    fake.sync(world, 0.0)
    assert left.reflected_light_intensity == 48 and fake.attr("in2", "units") == "pct"


def test_an_invalid_mode_is_refused_and_recorded(tree):
    fake, world = tree
    us = UltrasonicSensor(address="in1")
    us.mode = "COL-REFLECT"
    fake.sync(world, 0.0)
    assert us.mode == "US-DIST-CM"
    assert any("invalid mode" in e for e in fake.errors)


def test_layout_for_ports_and_wrong_devices(tmp_path, monkeypatch):
    layout = layout_for_ports({"left": "outA", "right": "outD", "m1": "", "m2": "",
                               "ultrasonic": "in4", "colour_left": "in2", "colour_right": ""})
    assert set(layout) == {"outA", "outD", "in4", "in2"}
    assert layout["in4"] == FakeDevice("lego-ev3-us", "ultrasonic")
    with pytest.raises(ValueError):
        FakeDevice("lego-ev3-us", "left")       # a sensor cannot show a motor
    # a wrong device on purpose: a colour sensor where the ultrasonic goes
    layout["in1"] = FakeDevice("lego-ev3-color", "colour_left")
    fake = FakeSysfs(str(tmp_path / "sys"), layout)
    monkeypatch.setattr(ev3dev2.Device, "DEVICE_ROOT_PATH", fake.root)
    with pytest.raises(ev3dev2.DeviceNotFound):
        UltrasonicSensor(address="in1")
    assert ColorSensor(address="in1").driver_name == "lego-ev3-color"
