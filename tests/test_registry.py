"""The registry holds plugins to their contracts when they register."""
import pytest

from executive import Navigator, Registry, Setting
from executive.registry import RegistryError


class Straight(Navigator):
    NAME = "straight"
    SETTINGS = (Setting("speed_dps", "float", 300.0, "deg/s", "cruise speed"),)

    def leg(self, start, target):
        raise NotImplementedError

    def turn(self, heading_deg):
        raise NotImplementedError


class Other(Straight):
    pass


class Half(Navigator):
    NAME = "half"

    def leg(self, start, target):
        raise NotImplementedError


def test_two_plugins_registering_one_module_name_is_an_error_naming_both():
    reg = Registry()
    reg.load_one("first", lambda: lambda r: r.add_module(Straight))
    reg.load_one("second", lambda: lambda r: r.add_module(Other))
    assert reg.modules["navigator"]["straight"] is Straight
    assert reg.broken == ["plugin 'second' failed to load: RegistryError: second: navigator 'straight' "
                          "is already registered by first"]


def test_the_same_class_registered_twice_is_fine():
    reg = Registry()
    reg.add_module(Straight)
    reg.add_module(Straight)
    assert reg.modules["navigator"] == {"straight": Straight}


def test_a_module_missing_a_method_is_refused_naming_it():
    with pytest.raises(RegistryError, match=r"Half \(navigator 'half'\) does not implement Navigator.turn$"):
        Registry().add_module(Half)


def test_a_plugin_command_name_taken_by_another_plugin_is_refused():
    reg = Registry()
    reg.load_one("a", lambda: lambda r: r.add_command("hello", lambda argv: 0))
    reg.load_one("b", lambda: lambda r: r.add_command("hello", lambda argv: 1))
    assert reg.commands["hello"]([]) == 0
    assert "command 'hello' is already registered by a" in reg.broken[0]


def test_settings_are_listed_under_their_own_name():
    reg = Registry()
    reg.add_module(Straight)
    (module,) = reg.describe()["modules"]
    assert module["settings"][0]["name"] == "speed_dps" and module["settings"][0]["direction"] == "setting"


def _even(value):
    if value % 2:
        raise ValueError(f"level must be even, got {value}")


def test_a_blackboard_entry_is_checked_where_a_mission_gives_it(tmp_path):
    from executive import BlackboardEntry, SourceErrors, default_registry, load_mission

    reg = Registry()
    reg.behaviours.update(default_registry().behaviours)   # `success`
    reg.load_one("levels", lambda: lambda r: r.add_blackboard_entry(
        BlackboardEntry("level", "even int", "an even level", _even)))
    reg.load_one("other", lambda: lambda r: r.add_blackboard_entry(
        BlackboardEntry("level", "int", "any level", int)))
    assert "blackboard entry 'level' is already defined by levels" in reg.broken[0]
    assert [e for e in reg.describe()["blackboard_entries"] if e["plugin"] != "executive"] == [
        {"key": "level", "type": "even int", "description": "an even level", "plugin": "levels"}]
    m = tmp_path / "m.yaml"
    m.write_text("blackboard:\n  level: 4\nroot: success\n")
    assert load_mission(str(m), reg).blackboard["level"] == 4
    m.write_text("blackboard:\n  other: 3\n  level: 3\nroot: success\n")
    with pytest.raises(SourceErrors) as err:
        load_mission(str(m), reg)
    assert [str(e) for e in err.value.errors] == [f"{m}:3:10: level must be even, got 3"]
