"""The page in a real browser: Playwright driving headless Chromium (Debian's
`chromium` package, through executable_path; `make system` installs it).
Every check reads the page's contract (docs/monitor.md: data-node-id,
data-status, data-role) and compares it with the trace, folded here.

ISTALLION_SCREENSHOTS=1 also writes docs/img/monitor_*.png."""
import math
import os
import shutil

import pytest

from .conftest import ROOT, event_ticks, failure_ticks, fold, records

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine: the browser tests need "
                                "Debian's chromium package (apt-get install -y chromium, or `make system`)")
sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install -e '.[test]')")

VIEWPORT = {"width": 1600, "height": 960}


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True)
        yield b
        b.close()


@pytest.fixture
def page(browser):
    """A fresh page; no script error may happen on it."""
    ctx = browser.new_context(viewport=VIEWPORT)
    pg = ctx.new_page()
    errors = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    yield pg
    ctx.close()
    assert not errors, errors


def show(page, url, query=""):
    page.goto(url + query)
    page.wait_for_selector("body[data-ready]", timeout=10000)


def shown_tick(page) -> int:
    return int(page.inner_text('[data-role="tick"]'))


def wait_tick(page, tick):
    page.wait_for_function(f"document.querySelector('[data-role=tick]').textContent === '{tick}'", timeout=5000)


def statuses(page) -> dict:
    return dict(page.eval_on_selector_all("[data-node-id]", "els => els.map(e => [Number(e.dataset.nodeId), "
                                                            "e.dataset.status])"))


def by_name(trace, st: dict) -> dict:
    names = [n[0] for n in records(trace)[0]["nodes"]]
    return {names[i]: s for i, s in st.items()}


DRAWN_POSE = """role => {
  const g = document.querySelector(`[data-role=${role}]`);
  const floor = document.querySelector('#field .floor').getBoundingClientRect();
  const m = g.getScreenCTM();
  const c = new DOMPoint(0, 0).matrixTransform(m), f = new DOMPoint(0, -10).matrixTransform(m);
  return {data: [Number(g.dataset.xCm), Number(g.dataset.yCm), Number(g.dataset.thetaDeg)],
          fx: (c.x - floor.left) / floor.width, fy: (floor.bottom - c.y) / floor.height,
          heading: Math.atan2(f.x - c.x, -(f.y - c.y)) * 180 / Math.PI};
}"""


def drawn_pose(page, role, size_cm=(1.0, 1.0)):
    """(the data attributes, and the pose as drawn): the glyph's axle and a point
    ahead of it on screen, back in field cm through the floor's box on screen
    (the floor spans the field: 0..width, 0..height cm)."""
    d = page.evaluate(DRAWN_POSE, role)
    return d["data"], d["fx"] * size_cm[0], d["fy"] * size_cm[1], d["heading"] % 360


def angle_diff(a, b):
    return abs((a - b + 180) % 360 - 180)


def test_the_tree_has_every_node_with_the_statuses_of_a_scrubbed_tick(page, serve, competition_trace):
    url = serve(competition_trace)
    show(page, url)
    n_nodes = len(records(competition_trace)[0]["nodes"])
    assert page.locator("[data-node-id]").count() == n_nodes
    ticks = records(competition_trace)[-1]["ticks"]
    assert shown_tick(page) == ticks  # a finished run opens at its end
    assert by_name(competition_trace, statuses(page)) == fold(competition_trace, ticks)["status"]
    for tick in (1, 700, 1850):
        page.locator("#tl-slider").fill(str(tick))
        wait_tick(page, tick)
        assert by_name(competition_trace, statuses(page)) == fold(competition_trace, tick)["status"], tick
        assert page.evaluate("location.search") == f"?tick={tick}"
    running = page.eval_on_selector_all('[data-status="RUNNING"]', "els => els.map(e => e.dataset.nodeId)")
    assert running and page.locator(".edge.s-RUNNING").count() == len(running) - 1  # the branch, root excluded


def test_the_robots_are_drawn_at_the_poses_of_the_tick(page, serve, competition_trace):
    url = serve(competition_trace)
    size = next(r["size_cm"] for r in records(competition_trace) if r.get("kind") == "field")
    for tick in (1, 640, 1500, 2900):
        show(page, url, f"?tick={tick}")
        assert shown_tick(page) == tick
        want = fold(competition_trace, tick)
        for role, key in (("robot-true", "true"), ("robot-est", "est")):
            data, x, y, heading = drawn_pose(page, role, size)
            assert data == pytest.approx(want[key], abs=1e-9), (tick, role)
            assert x == pytest.approx(want[key][0], abs=0.5) and y == pytest.approx(want[key][1], abs=0.5), \
                (tick, role, x, y, want[key])
            assert angle_diff(heading, want[key][2]) < 0.5, (tick, role, heading, want[key][2])


PATH_POINTS = """(name) => [...document.querySelectorAll(`[data-path=${name}] polyline`)]
  .map((p) => p.getAttribute("points")).filter((t) => t).map((t) => t.split(" ").map((xy) => xy.split(",").map(Number)))"""


def test_the_paths_are_drawn_up_to_the_tick_in_joined_pieces(page, serve, competition_trace):
    """Long paths are drawn in several polylines (a live run redraws only the last):
    they join end to end, start where the run started and end at the tick's pose."""
    url = serve(competition_trace)
    size = next(r["size_cm"] for r in records(competition_trace) if r.get("kind") == "field")
    ticks = [r for r in records(competition_trace) if r["type"] == "tick"]
    as_drawn = lambda p: [round(p[0], 1), round(size[1] - p[1], 1)]  # noqa: E731 (field y up, SVG y down)
    for tick in (640, 2900):
        show(page, url, f"?tick={tick}")
        for name, key in (("true", "true"), ("est", "est")):
            pieces = page.evaluate(PATH_POINTS, name)
            assert len(pieces) >= (2 if tick == 2900 else 1), (tick, name)  # a long path: several pieces
            for a, b in zip(pieces, pieces[1:]):
                assert a[-1] == b[0], (tick, name)
            assert pieces[0][0] == pytest.approx(as_drawn(ticks[0][key]), abs=0.06)
            assert pieces[-1][-1] == pytest.approx(as_drawn(fold(competition_trace, tick)[key]), abs=0.06)
        ghost = page.evaluate(PATH_POINTS, "ghost")
        assert ghost[-1][-1] == pytest.approx(as_drawn(ticks[-1]["true"]), abs=0.6)  # where the run goes


def us_at(trace, tick):
    value = None
    for r in records(trace):
        if r["type"] == "tick":
            if r["tick"] > tick:
                break
            value = r.get("us", value)
    return value


def test_the_sensors_the_plan_and_balls_in_flight_are_drawn(page, serve, competition_trace):
    recs = records(competition_trace)
    url = serve(competition_trace)
    # the ultrasonic cone carries the tick's reading; the plan's goal is the trip's goal
    for tick in (40, 700):
        show(page, url, f"?tick={tick}")
        assert float(page.get_attribute('[data-role="ultrasonic"]', "data-cm")) == us_at(competition_trace, tick)
    plans = [r for r in recs if r.get("kind") == "plan"]
    first_plan_tick = next(t for k, t in event_ticks(competition_trace) if k == "plan")
    show(page, url, f"?tick={first_plan_tick + 5}")
    goal = page.locator('[data-role="goal"]')
    assert goal.get_attribute("visibility") == "visible"
    assert [float(goal.get_attribute("data-x-cm")), float(goal.get_attribute("data-y-cm"))] == plans[0]["goal"]
    # a ball is in the air just after the first shot, and none long after the last
    shot_t = next(r["t"] for r in recs if r.get("kind") == "shot")
    tick_in_air = next(r["tick"] for r in recs if r["type"] == "tick" and r["t"] >= shot_t + 0.2)
    show(page, url, f"?tick={tick_in_air}")
    assert page.locator('[data-role="ball"]').count() == 1
    show(page, url, f"?tick={recs[-2]['tick'] if recs[-2]['type'] == 'tick' else 3000}")
    assert page.locator('[data-role="ball"]').count() == 0


def test_the_state_api_and_the_page_agree(page, serve, failing_trace):
    from .conftest import get_json

    url = serve(failing_trace)
    show(page, url, "?tick=30")
    code, state = get_json(f"{url}api/state?tick=30")
    assert code == 200
    assert statuses(page) == {d["id"]: d["status"] for d in state["nodes"]}
    data, *_ = drawn_pose(page, "robot-true")
    assert data == [state["true"][k] for k in ("x_cm", "y_cm", "theta_deg")]


def test_jump_to_failure_lands_on_the_failing_tick(page, serve, failing_trace):
    url = serve(failing_trace)
    first = failure_ticks(failing_trace)[0]
    show(page, url, "?tick=0")
    assert shown_tick(page) == 0 and set(statuses(page).values()) == {"INVALID"}
    page.click("#tl-next-fail")
    wait_tick(page, first)
    assert "FAILURE" in statuses(page).values()
    assert by_name(failing_trace, statuses(page)) == fold(failing_trace, first)["status"]
    page.click("#tl-next-fail")  # none after the last: it says so and stays
    assert page.locator("#tl-next-fail.nothing").count() == 1 and shown_tick(page) == first
    page.keyboard.press("Home")
    wait_tick(page, 0)
    page.keyboard.press("f")
    wait_tick(page, first)


def test_step_play_and_the_next_status_change(page, serve, failing_trace):
    url = serve(failing_trace)
    show(page, url, "?tick=10")
    page.click("#tl-step")
    wait_tick(page, 11)
    page.keyboard.press("ArrowLeft")
    wait_tick(page, 10)
    changes = [r["tick"] for r in records(failing_trace) if r["type"] == "tick" and r.get("nodes")]
    page.click("#tl-next-change")
    wait_tick(page, next(t for t in changes if t > 10))
    page.select_option("#tl-speed", "30")
    page.click("#tl-play")
    last = records(failing_trace)[-1]["ticks"]
    wait_tick(page, last)  # plays to the end and stops there
    assert page.locator("#tl-play.on").count() == 0


def test_events_are_filtered_by_kind_and_link_to_their_tick(page, serve, competition_trace):
    url = serve(competition_trace)
    show(page, url, "?tick=0")
    kinds = event_ticks(competition_trace)
    rows = page.locator("#events li")
    assert rows.count() == len(kinds)
    page.click('#ev-filter [data-kind="odometry_correction"]')
    visible = page.eval_on_selector_all("#events li", "els => els.filter(e => !e.hidden).map(e => e.dataset.kind)")
    assert visible == [k for k, _ in kinds if k != "odometry_correction"]
    shots = [t for k, t in kinds if k == "shot"]
    page.locator('#events li[data-kind="shot"] a').nth(2).click()
    wait_tick(page, shots[2])
    assert page.locator("#field .shot:not([style*='none'])").count() == 3  # the shots so far
    page.keyboard.press("Shift+ArrowRight")  # the next event shown: odometry corrections are hidden
    nxt = min(t for k, t in kinds if k != "odometry_correction" and t > shots[2])
    wait_tick(page, nxt)


def test_node_details_and_collapsing(page, serve, failing_trace):
    url = serve(failing_trace)
    show(page, url, "?tick=20")
    names = [n[0] for n in records(failing_trace)[0]["nodes"]]
    leg = names.index("first leg")
    page.hover(f'[data-node-id="{leg}"]')
    tip = page.locator("#tip")
    assert tip.is_visible()
    text = tip.inner_text()
    want = fold(failing_trace, 20)
    assert "first leg" in text and "Drive" in text and want["status"]["first leg"] in text
    if want["feedback"].get("first leg"):
        assert want["feedback"]["first leg"] in text
    root = names.index("short fail")
    page.click(f'[data-node-id="{root}"] .fold')
    hidden = page.eval_on_selector_all("[data-node-id]", "els => els.filter(e => e.offsetParent === null).length")
    assert hidden == len(names) - 1 and page.locator("[data-node-id]").count() == len(names)
    assert by_name(failing_trace, statuses(page)) == want["status"]  # folded nodes keep their statuses
    page.click(f'[data-node-id="{root}"] .fold')
    assert page.eval_on_selector_all("[data-node-id]", "els => els.filter(e => e.offsetParent).length") == len(names)


def test_a_200_node_tree_is_laid_out_as_a_readable_tree(page, serve, big_trace):
    url = serve(big_trace)
    show(page, url)
    nodes = records(big_trace)[0]["nodes"]
    assert len(nodes) > 200 and page.locator("[data-node-id]").count() == len(nodes)
    page.click("#tree-expand")
    boxes = page.eval_on_selector_all("[data-node-id]", """els => els.map(e => {
        const r = e.getBoundingClientRect();
        return [r.left, r.top, r.right, r.bottom, parseFloat(getComputedStyle(e.querySelector('.name')).fontSize)
                * (parseFloat(e.parentElement.style.zoom) || 1)];
    })""")
    index = {n[0]: i for i, n in enumerate(nodes)}
    for i, (name, _, parent) in enumerate(n[:3] for n in nodes):
        if parent is not None:  # a tree, not a list: each child right of its parent
            assert boxes[i][0] > boxes[index[parent]][2], name
    rows = sorted(boxes, key=lambda b: (b[0], b[1]))
    for a, b in zip(rows, rows[1:]):  # no two nodes overlap
        assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3])
    assert min(b[4] for b in boxes) >= 9  # names stay legible


def test_a_growing_trace_updates_the_page(page, serve, tmp_path, failing_trace):
    lines = failing_trace.read_text().splitlines(keepends=True)
    live = tmp_path / "trace.jsonl"
    live.write_text("".join(lines[:12]))
    url = serve(live, poll_s=0.02)
    show(page, url)
    assert page.locator("#s-live").is_visible()
    first = sum('"type":"tick"' in line for line in lines[:12])
    assert shown_tick(page) == first
    with open(live, "a") as fh:
        for line in lines[12:]:
            fh.write(line)
            fh.flush()
    last = records(failing_trace)[-1]["ticks"]
    wait_tick(page, last)  # following the newest tick
    page.wait_for_selector("#s-status.s-FAILURE")
    assert by_name(failing_trace, statuses(page)) == fold(failing_trace, last)["status"]
    assert not page.locator("#s-live").is_visible()


def test_a_sweep_listing_opens_a_failed_trial(page, serve, sweep_dir):
    url = serve(sweep_dir)
    show(page, url)
    rows = page.locator('[data-role="sweep"] tbody tr')
    assert rows.count() == 2
    assert page.locator('tr[data-seed="2"] a.open').count() == 0
    failed = page.locator('tr[data-seed="1"][data-success="false"]')
    assert "timed out" in failed.inner_text()
    failed.locator("a.open").click()
    page.wait_for_selector("body[data-ready]")
    assert page.url.endswith("/trial/1/")
    trace = sweep_dir / "trials" / "1" / "trace.jsonl"
    assert page.inner_text("#s-status") == "FAILURE"
    assert page.locator("[data-node-id]").count() == len(records(trace)[0]["nodes"])
    page.click("#tl-start")
    page.click("#tl-next-fail")
    wait_tick(page, failure_ticks(trace)[0])


@pytest.mark.skipif(not os.environ.get("ISTALLION_SCREENSHOTS"), reason="set ISTALLION_SCREENSHOTS=1 to write "
                    "docs/img/monitor_*.png")
def test_screenshots(page, serve, competition_trace, failing_trace, sweep_dir):
    img = ROOT / "docs" / "img"
    url = serve(competition_trace)
    kinds = event_ticks(competition_trace)
    moments = {"localize": [t for k, t in kinds if k == "localized"][0] - 120,
               "fire": [t for k, t in kinds if k == "shot"][2],
               "end": records(competition_trace)[-1]["ticks"]}
    for name, tick in moments.items():
        show(page, url, f"?tick={tick}")
        page.wait_for_timeout(300)
        page.screenshot(path=str(img / f"monitor_{name}.png"))
    show(page, url, f"?tick={moments['fire']}")
    names = [n[0] for n in records(competition_trace)[0]["nodes"]]
    page.hover(f'[data-node-id="{names.index("fire")}"]')
    page.wait_for_timeout(200)
    page.screenshot(path=str(img / "monitor_details.png"))
    show(page, serve(sweep_dir))
    page.screenshot(path=str(img / "monitor_sweep.png"))
    for name in ("localize", "fire", "end", "details", "sweep"):
        assert (img / f"monitor_{name}.png").stat().st_size > 20000
    assert not math.isnan(moments["fire"])
