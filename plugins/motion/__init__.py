"""Primitive motions usable before navigation exists: drive, rotate, stop."""


def register(registry) -> None:
    from .behaviours import Drive, Rotate, Stop

    for cls in (Drive, Rotate, Stop):
        registry.add_behaviour(cls)
