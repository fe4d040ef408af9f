"""Localization: ultrasonic (corner walls) and light (gridline crossing) localizers and behaviours."""


def register(registry) -> None:
    from .behaviours import Localize, LocalizeLight, LocalizeUltrasonic, SetPose
    from .light_localizer import CrossingLocalizer
    from .ultrasonic_localizer import WallEdgeLocalizer

    registry.add_module(WallEdgeLocalizer)
    registry.add_module(CrossingLocalizer)
    for cls in (LocalizeUltrasonic, LocalizeLight, Localize, SetPose):
        registry.add_behaviour(cls)
