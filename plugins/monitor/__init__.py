"""The web monitor (plugins/monitor/README.md): `istallion monitor TRACE | SWEEP_DIR` serves a page
that replays a run, or follows a trace as it is written."""


def register(registry) -> None:
    registry.add_command("monitor", monitor)


def monitor(argv: list) -> int:
    """`istallion monitor …` (aiohttp loads only when the command runs)."""
    from .cli import main

    return main(argv)


monitor.help = "watch a run in the browser: replay a trace, follow one being written, browse a sweep"
