"""Sensor filter services: ultrasonic median, colour mean (with gridline detection)."""


def register(registry) -> None:
    from .colour_filter import ColourMeanFilter
    from .ultrasonic_filter import UltrasonicMedianFilter

    registry.add_module(UltrasonicMedianFilter)
    registry.add_module(ColourMeanFilter)
