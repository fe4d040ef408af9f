"""MAVLink 2 link (SPEC §6): the `mavlink` link module, the mission-item behaviours and `istallion gcs`."""


def register(registry) -> None:
    from .behaviours import BEHAVIOURS
    from .gcs_cli import main as gcs_main
    from .link import MavlinkLink

    registry.add_module(MavlinkLink)
    for cls in BEHAVIOURS:
        registry.add_behaviour(cls)
    registry.add_command("gcs", gcs_main)
