"""Odometry correction from gridlines (two colour sensors), and UMBmark to measure it."""


def register(registry) -> None:
    from .behaviours import UmbmarkReturn, UmbmarkStart
    from .odometry_corrector import TwoSensorCorrector

    registry.add_module(TwoSensorCorrector)
    registry.add_behaviour(UmbmarkStart)
    registry.add_behaviour(UmbmarkReturn)
