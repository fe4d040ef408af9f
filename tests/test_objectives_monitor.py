"""The web monitor's summary bar shows a run whose tree succeeded with an objective missed as a
FAILURE, lists the objectives, and describes the time_limit event (panels.js, run in node with a
small DOM stand-in: no browser)."""
import json
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PANELS = os.path.join(ROOT, "plugins", "monitor", "static", "js", "panels.js")

SCRIPT = r"""
class Element {
  constructor(tag) { this.tag = tag; this.children = []; this.dataset = {}; this.textContent = "";
    this.attrs = {}; this.classList = { toggle() {} }; }
  setAttribute(k, v) { this.attrs[k] = v; }
  addEventListener() {}
  append(...c) { this.children.push(...c); }
  replaceChildren(...c) { this.children = c; }
}
globalThis.document = { createElement: (t) => new Element(t), createElementNS: (_, t) => new Element(t) };
const { renderSummary } = await import(process.argv[2]);
const parts = { "#s-mission": new Element("h1"), "#s-status": new Element("span"),
                "#s-reason": new Element("p"), "#s-facts": new Element("dl"), "#s-live": new Element("i") };
const host = { querySelector: (q) => parts[q] };
const end = { type: "end", t: 120, status: "SUCCESS", success: false, reason: "mission complete, but ...",
              ticks: 3000, stats: { shots: 5, hits: 0 }, errors: [],
              objectives: [{ name: "hits", met: false }, { name: "time", met: true }, { name: "back_home", met: null }] };
renderSummary(host, { start: { mission: "competition" }, end, ticks: 0 }, false);
const facts = Object.fromEntries(parts["#s-facts"].children.map((f) => [f.children[0].textContent, f.children[1].textContent]));
console.log(JSON.stringify({ status: parts["#s-status"].textContent, facts }));
"""


@pytest.mark.skipif(shutil.which("node") is None, reason="node is not installed")
def test_the_summary_bar_says_failure_and_lists_the_objectives(tmp_path):
    script = tmp_path / "summary.mjs"
    script.write_text(SCRIPT)
    out = subprocess.run(["node", str(script), "file://" + PANELS], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout)
    assert got["status"] == "FAILURE"
    assert got["facts"]["objectives"] == "hits NOT MET · time met · back_home unknown"
