"""Navigation: the heading-hold navigator, pathfinders, the watchful pilot,
obstacle avoiders, and the go_to / follow_path / face / return_to_start behaviours."""


def register(registry) -> None:
    from executive import BlackboardEntry

    from .behaviours import Face, FollowPath, GoTo, ReturnToStart
    from .navigator import HeadingHoldNavigator
    from .obstacle_avoider import AStarAvoider, SwapAxesAvoider, WallFollowAvoider
    from .pathfinder import AStarPathfinder, AxisPathfinder, SegmentedPathfinder
    from .pilot import WatchfulPilot
    from .zones import parse_zones

    for module in (HeadingHoldNavigator, AxisPathfinder, SegmentedPathfinder, AStarPathfinder,
                   WatchfulPilot, SwapAxesAvoider, AStarAvoider, WallFollowAvoider):
        registry.add_module(module)
    for behaviour in (GoTo, FollowPath, Face, ReturnToStart):
        registry.add_behaviour(behaviour)
    # the shared contract of no-go zones, so a mission's or an instructions file's zones are checked at load
    registry.add_blackboard_entry(BlackboardEntry(
        "no_go", "list of zones (cm, field frame)",
        "zones the robot keeps out of: {circle: {center: [x, y], radius_cm: r}} or "
        "{polygon: [[x, y], [x, y], [x, y], ...]}", parse_zones))
