"""The error lines the README and docs/missions.md show for bad instructions are what the tool prints:
a change of the competition mission moves the places they cite (they said 29:44 once the file had
grown to 46:44)."""
import os
import re

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMPETITION = os.path.join(ROOT, "missions", "competition.yaml")


def shown_lines(doc: str) -> list[str]:
    """The doc's `bad.yaml:` lines about instructions for the competition mission."""
    with open(os.path.join(ROOT, doc), encoding="utf-8") as fh:
        return re.findall(r"^bad\.yaml:\d+:\d+: .* at missions/competition\.yaml:.*$", fh.read(), flags=re.M)


def test_the_bad_instruction_lines_in_the_docs_are_the_tools(tmp_path, capsys, monkeypatch):
    (tmp_path / "bad.yaml").write_text("parameters:\n  start_corner: 7\n  launch_point: [30, 4]\n")
    monkeypatch.chdir(tmp_path)
    assert main(["validate", COMPETITION, "--instructions", "bad.yaml"]) == 2
    printed = capsys.readouterr().err.replace(COMPETITION, "missions/competition.yaml").splitlines()
    for doc in ("README.md", os.path.join("docs", "missions.md")):
        lines = shown_lines(doc)
        assert lines, doc
        assert set(lines) <= set(printed), (doc, lines, printed)
