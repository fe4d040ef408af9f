"""Ball launcher: the two-motor crossbow module, the fire and choose_launch_point behaviours."""


def register(registry) -> None:
    from .behaviours import ChooseLaunchPoint, Fire
    from .ball_launcher import Crossbow

    registry.add_module(Crossbow)
    registry.add_behaviour(Fire)
    registry.add_behaviour(ChooseLaunchPoint)
