"""Sensor filter services: ultrasonic median, colour mean (with gridline detection)."""


def register(registry) -> None:
    from .modules import ColourMeanFilter, UltrasonicMedianFilter

    registry.add_module(UltrasonicMedianFilter)
    registry.add_module(ColourMeanFilter)
