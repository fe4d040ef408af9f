"""Ball launcher: the two-motor crossbow module and the fire behaviour."""


def register(registry) -> None:
    from .behaviours import Fire
    from .ball_launcher import Crossbow

    registry.add_module(Crossbow)
    registry.add_behaviour(Fire)
