"""Simulator plugin: the `sim` driver (a pymunk world) and field files."""


def register(registry) -> None:
    from executive import ConfigKind

    from .driver import SimDriver
    from .field import FIELD_SETTINGS, check_field_file

    registry.add_module(SimDriver)
    registry.add_config_kind(ConfigKind("field", "field", check_field_file,
                                        "simulator field: walls, gridlines, obstacles, targets, start "
                                        "(plugins/sim/README.md)", keys=tuple(p.name for p in FIELD_SETTINGS)))
