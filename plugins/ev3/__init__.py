"""EV3 driver plugin: ev3dev2 on the brick, or a brick agent over TCP."""


def register(registry) -> None:
    from .driver import Ev3Driver

    registry.add_module(Ev3Driver)
