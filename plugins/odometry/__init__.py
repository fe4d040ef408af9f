"""Odometer plugin: midpoint integration and the original end-of-step form."""


def register(registry) -> None:
    from .odometer import EndOfStepOdometer, MidpointOdometer

    registry.add_module(MidpointOdometer)
    registry.add_module(EndOfStepOdometer)
