"""Export (plugins/export/README.md): `istallion export TRACE --mcap OUT.mcap`, a run as MCAP for Foxglove."""


def register(registry) -> None:
    registry.add_command("export", export)


def export(argv: list) -> int:
    """`istallion export …` (the mcap package loads only when the command runs)."""
    from .cli import main

    return main(argv)


export.help = "write a run's trace as an MCAP file for Foxglove (field, robot, poses, tree status changes)"
