"""MAVLink 2 link (plugins/mavlink/README.md): the `mavlink` link module, the mission-item behaviours and `istallion gcs`."""


def register(registry) -> None:
    from .behaviours import BEHAVIOURS
    from .link import MavlinkLink

    registry.add_module(MavlinkLink)
    for cls in BEHAVIOURS:
        registry.add_behaviour(cls)
    registry.add_command("gcs", gcs)


def gcs(argv: list) -> int:
    """`istallion gcs …` (pymavlink loads only when the command runs)."""
    from .gcs_cli import main

    return main(argv)


gcs.help = "a small ground station: send instructions, start, stop, watch telemetry"
