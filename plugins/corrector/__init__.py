"""Odometry correction from gridlines (two colour sensors), and UMBmark to measure it."""


def register(registry) -> None:
    from .corrector import OdometryCorrector
    from .umbmark import UmbmarkReturn, UmbmarkStart

    registry.add_module(OdometryCorrector)
    registry.add_behaviour(UmbmarkStart)
    registry.add_behaviour(UmbmarkReturn)
