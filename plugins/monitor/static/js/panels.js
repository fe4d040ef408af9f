// The summary bar, the blackboard and the events list.

import { el, num, short } from "./util.js";

/** Mission, seed, status, reason, time, errors, shots and hits (from the end line when there is one). */
export function renderSummary(host, trace, live) {
  const s = trace.start || {}, end = trace.end;
  // a tree that succeeded with an objective missed is a failed run (trace format 4: end.success)
  const status = end ? (end.status === "SUCCESS" && end.success === false ? "FAILURE" : end.status)
    : trace.start ? "RUNNING" : "WAITING";
  const stats = (end && end.stats) || {};
  const lastT = trace.ticks ? trace.t[trace.ticks - 1] : 0;
  const facts = [
    ["seed", s.seed ?? "–"], ["robot", s.robot ?? "–"],
    ["time", `${num(end ? end.t : lastT, 1)} s`], ["ticks", end ? end.ticks : trace.ticks],
    ["shots", stats.shots ?? trace.shots], ["hits", stats.hits ?? trace.hits],
    ["collisions", stats.collisions ?? trace.collisions],
  ];
  const tru = trace.ticks ? trace.tru[trace.ticks - 1] : null, est = trace.ticks ? trace.est[trace.ticks - 1] : null;
  if (tru && est) {
    const d = Math.hypot(tru[0] - est[0], tru[1] - est[1]);
    const dh = Math.abs(((tru[2] - est[2] + 540) % 360) - 180);
    facts.push(["pose error", `${num(d, 2)} cm · ${num(dh, 2)}°`]);
  }
  const errors = end && Array.isArray(end.errors) ? end.errors : [];
  facts.push(["errors", errors.length ? errors.join("; ") : "none"]);
  const objectives = end && Array.isArray(end.objectives) ? end.objectives : [];
  if (objectives.length) {
    const mark = (o) => (o.met === true ? "met" : o.met === false ? "NOT MET" : "unknown");
    facts.push(["objectives", objectives.map((o) => `${o.name} ${mark(o)}`).join(" · ")]);
  }
  host.querySelector("#s-mission").textContent = s.mission || "…";
  const pill = host.querySelector("#s-status");
  pill.textContent = status;
  pill.className = `pill big s-${status}`;
  host.querySelector("#s-reason").textContent = end ? end.reason : live ? "running…" : "";
  host.querySelector("#s-reason").title = end ? end.reason : "";
  renderFacts(host.querySelector("#s-facts"), facts, errors.length > 0);
  host.querySelector("#s-live").hidden = !live || !!end;
}

/** The summary's facts, touching only what changed (a live page updates them every second). */
function renderFacts(host, facts, bad) {
  const keys = facts.map(([k]) => k).join("|");
  if (host.dataset.keys !== keys) {
    host.dataset.keys = keys;
    host.replaceChildren(...facts.map(([k]) => el("div", { class: `fact f-${k.replace(" ", "-")}` },
      el("dt", { text: k }), el("dd"))));
  }
  facts.forEach(([k, v], i) => {
    const fact = host.children[i], dd = fact.children[1], text = String(v);
    if (dd.textContent !== text) { dd.textContent = text; dd.title = text; }
    if (k === "errors") fact.classList.toggle("bad", bad);
  });
}

export class BlackboardView {
  constructor(host) { this.host = host; this.rows = new Map(); }

  build() { this.host.replaceChildren(); this.rows.clear(); }

  render(trace, tick) {
    const entries = trace.blackboardAt(tick);
    const keep = new Set();
    for (const { key, value, since } of entries) {
      keep.add(key);
      let row = this.rows.get(key);
      if (!row) {
        row = el("tr", { "data-key": key }, el("th", { text: key }), el("td"));
        this.rows.set(key, row);
      }
      const text = short(value, 120);
      const td = row.children[1];
      if (td.textContent !== text) { td.textContent = text; td.title = JSON.stringify(value); }
      row.classList.toggle("changed", since === tick && tick > 0);
      row.classList.toggle("recent", since !== tick && tick - since < 25 && since > 0);
      row.title = `set at tick ${since}`;
    }
    for (const [key, row] of this.rows) if (!keep.has(key)) { row.remove(); this.rows.delete(key); }
    const ordered = entries.map((e) => this.rows.get(e.key));
    if (ordered.some((r, i) => this.host.children[i] !== r)) this.host.replaceChildren(...ordered);
    if (!entries.length) this.host.replaceChildren(el("tr", { class: "empty" }, el("td", { text: tick ? "empty" : "before the first tick" })));
  }
}

const DESCRIBE = {
  shot: (r) => `${r.hit ? "hit" : "missed"}${typeof r.miss_cm === "number" ? ` · ${r.miss_cm.toFixed(1)} cm off` : ""}` +
               (Array.isArray(r.landed) ? ` · landed (${num(r.landed[0])}, ${num(r.landed[1])})` : "") +
               (r.blocked ? ` · blocked by ${r.blocked}` : ""),
  collision: (r) => `with ${r.what ?? "?"} at (${num(r.x)}, ${num(r.y)})`,
  goal_reached: (r) => (Array.isArray(r.point) ? `(${num(r.point[0])}, ${num(r.point[1])})` : ""),
  localized: (r) => (r.pose_est ? `at (${num(r.pose_est.x_cm)}, ${num(r.pose_est.y_cm)}) ${num(r.pose_est.theta_deg)}°` : ""),
  log: (r) => `${r.level && r.level !== "info" ? r.level + ": " : ""}${r.message ?? ""}`,
  odometry_correction: (r) => `${r.axis} line ${num(r.line_cm)} cm · Δθ ${num(r.dtheta_deg, 2)}° · Δ ${num(r.dcoord_cm, 2)} cm`,
  launcher: (r) => `${r.action}${r.balls_left != null ? ` · ${r.balls_left} left` : ""}`,
  fired: (r) => `ball ${r.ball} · ${r.balls_left} left`,
  estop: (r) => r.reason ?? "",
  time_limit: (r) => `${num(r.limit_s, 0)} s ran out${r.running ? ` · stopped ${r.running}` : ""}` +
                     (r.fallback ? ` · then ${r.fallback}` : ""),
  blackboard: (r) => `${Object.keys(r.values || {}).length} initial values`,
  field: (r) => (Array.isArray(r.size_cm) ? `${num(r.size_cm[0], 0)} × ${num(r.size_cm[1], 0)} cm, ${(r.obstacles || []).length} obstacles` : ""),
};

function describe(ev) {
  const f = DESCRIBE[ev.kind];
  if (f) { try { return f(ev.rec); } catch { /* fall through to the generic text */ } }
  const skip = new Set(["type", "t", "kind"]);
  return Object.entries(ev.rec).filter(([k]) => !skip.has(k)).slice(0, 4).map(([k, v]) => `${k} ${short(v, 24)}`).join(" · ");
}

export class EventsView {
  constructor(list, filters, onJump) {
    this.list = list;
    this.filters = filters;
    this.onJump = onJump;
    this.hiddenKinds = new Set();
    this.nowRows = [];
  }

  build(trace) {
    this.trace = trace;
    this.list.replaceChildren();
    this.rows = [];
    this.current = -1;
    this.chipped = -1;
    this.grow();
  }

  /** Rows for the events not shown yet; the filter chips with their counts. */
  grow() {
    const t = this.trace;
    for (let i = this.rows.length; i < t.events.length; i++) {
      const ev = t.events[i];
      const row = el("li", { class: "ev future", "data-kind": ev.kind, "data-tick": ev.tick },
        el("a", { href: `?tick=${ev.tick}`, class: "ev-tick", text: `${num(ev.t, 2)} s`, title: `tick ${ev.tick}`,
                  onclick: (e) => { e.preventDefault(); this.onJump(ev.tick); } }),
        el("span", { class: `kind k-${ev.kind}`, text: ev.kind }),
        el("span", { class: "ev-text", text: describe(ev) }));
      row.hidden = this.hiddenKinds.has(ev.kind);
      this.rows.push(row);
      this.list.append(row);
    }
    if (this.chipped !== t.events.length) { this.chipped = t.events.length; this._chips(); }
  }

  _chips() {
    const t = this.trace;
    const kinds = [...t.kinds.entries()].sort((a, b) => b[1] - a[1]);
    this.filters.replaceChildren(...kinds.map(([kind, n]) => el("button", {
      class: `chip k-${kind}${this.hiddenKinds.has(kind) ? " off" : ""}`, "data-kind": kind,
      title: `show or hide ${kind} events`, text: `${kind} ${n}`,
      onclick: () => this.toggle(kind) })));
  }

  toggle(kind) {
    if (this.hiddenKinds.has(kind)) this.hiddenKinds.delete(kind); else this.hiddenKinds.add(kind);
    for (const row of this.rows) row.hidden = this.hiddenKinds.has(row.dataset.kind);
    this._chips();
  }

  /** Ticks of the events shown (for “next event”). */
  visibleTicks() {
    return this.trace.events.filter((ev) => !this.hiddenKinds.has(ev.kind)).map((ev) => ev.tick);
  }

  render(tick, follow) {
    const idx = this.trace.eventIndexAt(tick), moved = idx !== this.current;
    if (moved) {
      const lo = Math.min(idx, this.current), hi = Math.max(idx, this.current);
      for (let i = Math.max(0, lo); i <= hi && i < this.rows.length; i++) this.rows[i].classList.toggle("future", i > idx);
      if (this.current >= 0 && this.current < this.rows.length) this.rows[this.current].classList.remove("last");
      if (idx >= 0) this.rows[idx].classList.add("last");
      this.current = idx;
    }
    for (const r of this.nowRows) r.classList.remove("now");
    this.nowRows = [];
    for (let i = idx; i >= 0 && this.trace.events[i].tick === tick; i--) {
      this.rows[i].classList.add("now");
      this.nowRows.push(this.rows[i]);
    }
    if (moved && follow && idx >= 0 && !this.list.matches(":hover")) {
      const row = this.rows[idx], box = this.list.getBoundingClientRect(), r = row.getBoundingClientRect();
      if (r.top < box.top || r.bottom > box.bottom) this.list.scrollTop += r.top - box.top - box.height / 2;
    }
  }
}
