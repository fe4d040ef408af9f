"""Navigation: the heading-hold navigator, pathfinders, the watchful pilot,
obstacle avoiders, and the go_to / follow_path / face / return_to_start behaviours."""


def register(registry) -> None:
    from .behaviours import Face, FollowPath, GoTo, ReturnToStart
    from .navigator import HeadingHoldNavigator
    from .obstacle_avoider import AStarAvoider, SwapAxesAvoider, WallFollowAvoider
    from .pathfinder import AStarPathfinder, AxisPathfinder, SegmentedPathfinder
    from .pilot import WatchfulPilot

    for module in (HeadingHoldNavigator, AxisPathfinder, SegmentedPathfinder, AStarPathfinder,
                   WatchfulPilot, SwapAxesAvoider, AStarAvoider, WallFollowAvoider):
        registry.add_module(module)
    for behaviour in (GoTo, FollowPath, Face, ReturnToStart):
        registry.add_behaviour(behaviour)
    # the no-go zones' contract (the blackboard's `no_go`) is the engine's: executive.parse_zones, checked at load
