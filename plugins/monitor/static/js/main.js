// The monitor page: loads the trace from its server (api/trace), follows it as
// it grows (api/live, server-sent events), and shows the state at the current
// tick in every view. The URL carries the tick (?tick=N). When everything is
// on screen for the first time, <body data-ready> is set, and data-ready-ms holds
// the milliseconds since the navigation started (tests, benchmarks).

import { Trace } from "./trace.js";
import { TreeView } from "./tree.js";
import { FieldView } from "./field.js";
import { BlackboardView, EventsView, renderSummary } from "./panels.js";
import { Timeline } from "./timeline.js";
import { clamp, firstAfter, lastBefore } from "./util.js";

const LIVE_REDRAW_HZ = 5;  // redraws a second while following a run being written
const LIVE_PANELS_MS = 1000;  // how often the tree, blackboard and events follow a live run

const $ = (id) => document.getElementById(id);

class App {
  constructor() {
    this.trace = new Trace();
    this.tick = 0;
    this.playing = false;
    this.speed = 4;
    this.follow = true;     // pinned to the newest tick (a live run); scrubbing unpins
    this.pending = [];      // live records not yet folded in
    this.lines = 0;
    this.phase = Math.random() * (1000 / LIVE_REDRAW_HZ);  // of this page's live redraws
    this.tree = new TreeView($("tree"), $("tip"), () => {}, $("tree-count"));
    this.field = new FieldView($("field"), $("field-readout"));
    this.bb = new BlackboardView($("bb"));
    this.events = new EventsView($("events"), $("ev-filter"), (tick) => this.jump(tick));
    this.timeline = new Timeline($("timeline"), {
      scrub: (tick) => this.jump(tick),
      toggle: () => (this.playing ? this.stop() : this.play()),
      speed: (s) => { this.speed = s; },
      start: () => this.jump(0), end: () => { this.go(this.trace.ticks); this.follow = true; },
      back: () => this.jump(this.tick - 1), step: () => this.jump(this.tick + 1),
      prevEvent: () => this.jumpTo(lastBefore(this.events.visibleTicks(), this.tick), "tl-prev-ev", "no event before"),
      nextEvent: () => this.jumpTo(firstAfter(this.events.visibleTicks(), this.tick), "tl-next-ev", "no event after"),
      nextChange: () => this.jumpTo(firstAfter(this.trace.changeTicks, this.tick), "tl-next-change", "no change after"),
      nextFailure: () => this.jumpTo(firstAfter(this.trace.failTicks, this.tick), "tl-next-fail", "no failure after"),
    });
    $("tree-expand").onclick = () => this.tree.expandAll();
    $("tree-idle").onclick = () => this.tree.collapseIdle();
    $("tree-running").onclick = () => this.tree.scrollToRunning();
    $("tree-fit").onclick = () => this.tree.fit();
    $("tree-zoom-in").onclick = () => this.tree.setZoom(this.tree.zoom * 1.2);
    $("tree-zoom-out").onclick = () => this.tree.setZoom(this.tree.zoom / 1.2);
    document.addEventListener("keydown", (e) => this.key(e));
    document.addEventListener("click", (e) => { if (!e.target.closest(".node")) { this.tree.pinned = -1; this.tree.render(this.tick); } });
    if (location.pathname.startsWith("/trial/")) {
      $("s-back").title = "back to the sweep";
      $("s-back").classList.add("back");
    }
  }

  async load() {
    const wanted = new URLSearchParams(location.search).get("tick");
    const early = window.traceRequest;  // started by the page before its scripts loaded
    window.traceRequest = null;
    const resp = await (early || fetch("api/trace", { cache: "no-store" }));
    if (!resp.ok) { this.banner((await resp.json()).error || `the trace: ${resp.status}`, true); return; }
    this.lines = Number(resp.headers.get("X-Trace-Lines")) || 0;
    this.trace.reset();
    for (const line of (await resp.text()).split("\n")) if (line) this.trace.feed(JSON.parse(line));
    const n = this.trace.ticks;
    const asked = wanted !== null && /^\d+$/.test(wanted) ? Number(wanted) : null;
    this.follow = asked === null && !this.trace.ended;
    this.tick = asked === null ? n : clamp(asked, 0, n);
    this.build();
    this.go(this.tick, { url: asked !== null });
    this.renderNow(true);
    // on screen: after the frame that paints this state
    requestAnimationFrame(() => setTimeout(() => {
      document.body.dataset.readyMs = performance.now().toFixed(1);
      document.body.dataset.ready = "1";
    }, 0));
    this.info();
    this.live();
  }

  build() {
    const t = this.trace;
    document.title = t.start ? `${t.start.mission} · iStallion monitor` : "iStallion monitor";
    this.tree.build(t, this.tick);
    this.field.build(t);
    this.bb.build();
    this.events.build(t);
    this.grown();
  }

  grown() {
    const t = this.trace;
    this.timeline.setRange(t.ticks);
    document.body.dataset.ticks = String(t.ticks);
  }

  async info() {
    try {
      const info = await (await fetch("api/info", { cache: "no-store" })).json();
      if (info.error) this.banner(info.error, true);
      else if (info.warnings && info.warnings.length) this.banner(`${info.warnings.length} line(s) skipped: ${info.warnings[0]}`);
    } catch { /* the server went away: the page still shows what it has */ }
  }

  banner(text, bad = false) {
    const b = $("banner");
    b.textContent = text;
    b.classList.toggle("bad", bad);
    b.hidden = !text;
  }

  // -- live ----------------------------------------------------------------------
  live() {
    if (this.source) this.source.close();
    const src = this.source = new EventSource(`api/live?from=${this.lines}`);
    src.onmessage = (e) => {
      for (const line of e.data.split("\n")) {  // an event: the records written since the last one
        this.pending.push(JSON.parse(line));
        this.lines++;
      }
      // a live run redraws at most LIVE_REDRAW_HZ: on a 2-core robot laptop the browser's
      // rendering competes with the control loop for the CPU. Each page redraws at its own
      // random phase, so that several pages do not all take the CPU at the same instant.
      if (!this.flushing) {
        this.flushing = true;
        const period = 1000 / LIVE_REDRAW_HZ;
        const wait = period - ((performance.now() - this.phase) % period);
        setTimeout(() => requestAnimationFrame(() => this.flush()), wait);
      }
    };
    src.addEventListener("reset", () => { src.close(); this.source = null; this.load(); });
  }

  flush() {
    this.flushing = false;
    const recs = this.pending;
    this.pending = [];
    const hadStart = !!this.trace.start;
    for (const r of recs) this.trace.feed(r);
    if (!hadStart && this.trace.start) this.build();
    else { this.field.grow(); this.events.grow(); this.grown(); }
    if (this.follow) this.tick = this.trace.ticks;
    this.renderNow();  // in this frame: flush() runs in an animation frame already
  }

  // -- moving in time ----------------------------------------------------------------
  go(tick, { url = true } = {}) {
    this.tick = clamp(Math.round(tick), 0, this.trace.ticks);
    if (url) this.url();
    if (!this.frame) this.frame = requestAnimationFrame(() => { this.frame = 0; this.renderNow(); });
  }

  jump(tick) {
    this.stop();
    this.follow = false;
    this.go(tick);
  }

  jumpTo(tick, button, message) {
    if (tick === null) { this.timeline.flash(button, message); return; }
    this.jump(tick);
  }

  url() {
    const now = performance.now();
    if (this.playing && now - (this.urlAt || 0) < 500) return;
    this.urlAt = now;
    history.replaceState(null, "", `?tick=${this.tick}`);
  }

  renderNow(first = false) {
    const t = this.trace, tick = this.tick;
    if (!t.start) return;
    // following a live run, the field and the tick move at every redraw; the tree, the
    // blackboard and the events (the costly panels) once a second, and whenever the run ends
    const now = performance.now();
    const panels = first || !this.follow || t.ended || now - (this.panelsAt || 0) >= LIVE_PANELS_MS;
    if (panels) {
      this.panelsAt = now;
      this.tree.render(tick);
      this.bb.render(t, tick);
      this.events.render(tick, first || this.playing || this.follow);
      this.timeline.drawMarks(t);
      renderSummary($("summary"), t, !t.ended);
    } else if (!this.panelTimer) {  // the panels catch up even if no record comes for a while
      this.panelTimer = setTimeout(() => { this.panelTimer = 0; this.panelsAt = 0; this.renderNow(); }, LIVE_PANELS_MS);
    }
    this.field.render(tick);
    this.timeline.setTick(tick, t.timeAt(tick));
  }

  play() {
    const t = this.trace;
    if (!t.ticks) return;
    if (this.tick >= t.ticks) this.tick = 0;
    this.follow = false;
    this.playing = true;
    this.timeline.setPlaying(true);
    let clock = t.timeAt(this.tick), last = performance.now();
    const step = (now) => {
      if (!this.playing) return;
      clock += ((now - last) / 1000) * this.speed;
      last = now;
      const tick = Math.max(this.tick, t.tickAtTime(clock));
      this.go(tick);
      if (tick >= t.ticks && t.ended) { this.stop(); this.url(); return; }
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }

  stop() {
    if (!this.playing) return;
    this.playing = false;
    this.timeline.setPlaying(false);
    this.url();
  }

  key(e) {
    if (e.target.closest("input, select, textarea") && e.key !== " ") return;
    const keys = {
      " ": () => (this.playing ? this.stop() : this.play()),
      ArrowLeft: () => (e.shiftKey ? $("tl-prev-ev").click() : this.jump(this.tick - 1)),
      ArrowRight: () => (e.shiftKey ? $("tl-next-ev").click() : this.jump(this.tick + 1)),
      Home: () => this.jump(0), End: () => $("tl-end").click(),
      f: () => $("tl-next-fail").click(), c: () => $("tl-next-change").click(),
      Escape: () => { this.tree.pinned = -1; this.tree.render(this.tick); },
    };
    const f = keys[e.key];
    if (f) { e.preventDefault(); f(); }
  }
}

const app = new App();
window.istallionMonitor = app;  // for scripts and the browser console
app.load().catch((err) => app.banner(`cannot show this trace: ${err.message}`, true));
