"""Localization: ultrasonic (corner walls) and light (gridline crossing) localizers and behaviours."""


def register(registry) -> None:
    from .behaviours import Localize, LocalizeLight, LocalizeUltrasonic, SetPose
    from .light import LightLocalizer
    from .ultrasonic import UltrasonicLocalizer

    registry.add_module(UltrasonicLocalizer)
    registry.add_module(LightLocalizer)
    for cls in (LocalizeUltrasonic, LocalizeLight, Localize, SetPose):
        registry.add_behaviour(cls)
