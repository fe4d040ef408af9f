import math

import pytest

from plugins.mavlink.params import ParamError, ParamSpec, ParamTable, float32, map_params


def test_spec_rejects_bad_declarations():
    with pytest.raises(ParamError):
        ParamSpec("start_corner", "int", 0, 0, 3)          # lower case
    with pytest.raises(ParamError):
        ParamSpec("A_VERY_LONG_NAME_X", "int", 0, 0, 3)    # 18 chars > 16
    with pytest.raises(ParamError):
        ParamSpec("X", "int", 5, 0, 3)                     # default out of range
    with pytest.raises(ParamError):
        ParamSpec("X", "str", 0, 0, 3)
    ParamSpec("SIXTEEN_CHARS_OK", "int", 0, 0, 3)


def test_int_coercion_from_real32():
    s = ParamSpec("BALLS", "int", 3, 0, 20)
    assert s.coerce(7.0) == 7 and isinstance(s.coerce(7.0), int)
    with pytest.raises(ParamError):
        s.coerce(2.5)
    with pytest.raises(ParamError):
        s.coerce(21.0)
    with pytest.raises(ParamError):
        s.coerce(float("nan"))


def test_float_bounds_compare_in_float32():
    s = ParamSpec("GAIN", "float", 0.5, 0.0, 1.1)
    assert s.coerce(1.1) == float32(1.1)        # float32(1.1) > 1.1, still accepted
    with pytest.raises(ParamError):
        s.coerce(1.2)
    with pytest.raises(ParamError):
        s.coerce(math.inf)


def test_table_set_keeps_old_value_on_rejection():
    t = ParamTable(map_params())
    assert t.set("START_CORNER", 2.0) == (0, 2)
    with pytest.raises(ParamError):
        t.set("START_CORNER", 4.0)
    assert t.get("START_CORNER") == 2
    with pytest.raises(KeyError):
        t.set("NOPE", 1.0)


def test_table_indices_and_duplicates():
    t = ParamTable([ParamSpec("A", "int", 0, 0, 1), ParamSpec("B", "float", 0.25, 0, 1)])
    assert t.index("B") == 1 and t.name_at(0) == "A" and len(t) == 2
    with pytest.raises(ParamError):
        ParamTable([ParamSpec("A", "int", 0, 0, 1), ParamSpec("A", "int", 0, 0, 1)])


def test_map_params_cover_the_map_information():
    names = {s.name for s in map_params()}
    assert {"START_CORNER", "FIELD_X", "FIELD_Y", "LAUNCH_X", "LAUNCH_Y", "TARGET_X", "TARGET_Y",
            "BALLS", "LINK_LOSS"} <= names
