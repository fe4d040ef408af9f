// A run's trace (docs/trace.md), fed one record at a time, and the state at any tick.
// The fold is the server's (plugins/monitor/model.py, docs/monitor.md): a node's status
// at tick N is the last one written for it in ticks 1..N (INVALID if none); an event
// belongs to the first tick line after it (one after the last tick line: the last tick).

import { lastAtOrBefore } from "./util.js";

const FAILURE = "FAILURE";

/** Values that change at some ticks: the value at a tick is the last one set. */
class Changes {
  constructor() { this.ticks = []; this.values = []; }
  push(tick, value) {
    const n = this.ticks.length;
    if (n && this.ticks[n - 1] === tick) this.values[n - 1] = value;
    else { this.ticks.push(tick); this.values.push(value); }
  }
  /** [value, tick it was set] at `tick`, or [fallback, 0]. */
  at(tick, fallback) {
    const i = lastAtOrBefore(this.ticks, tick);
    return i < 0 ? [fallback, 0] : [this.values[i], this.ticks[i]];
  }
}

export class Trace {
  constructor() { this.reset(); }

  reset() {
    this.start = null;
    this.version = 0;
    this.nodes = [];          // {id, name, cls, parent, type, params, children: [ids], depth}
    this.index = new Map();   // name -> id
    this.root = -1;
    this.t = [];              // per tick (index tick-1): time, poses
    this.est = [];
    this.tru = [];
    this.status = [];         // per node: Changes of its status
    this.feedback = [];       // per node: Changes of its feedback message
    this.bb = new Map();      // key -> Changes (null: removed)
    this.changeTicks = [];    // ticks where some node's status changed
    this.failTicks = [];      // ticks where some node became FAILURE
    this.events = [];         // {tick, t, kind, rec}
    this.kinds = new Map();   // kind -> count
    this.field = null;        // the simulator's field event, if any
    this.geometry = null;     // the robot's nominal geometry (start line), if any
    this.us = new Changes();  // the raw ultrasonic reading, when it changed
    this.plans = [];          // plan events: {tick, t, points}
    this.reached = [];        // goal_reached events: {tick, point}
    this.end = null;
    this.records = 0;
    this.shots = 0;
    this.hits = 0;
    this.collisions = 0;
  }

  get ticks() { return this.t.length; }
  get ended() { return this.end !== null; }

  /** One record (a parsed line of the trace). */
  feed(rec) {
    this.records++;
    if (rec.type === "start") this._start(rec);
    else if (rec.type === "tick") this._tick(rec);
    else if (rec.type === "event") this._event(rec);
    else if (rec.type === "end") this._end(rec);
  }

  _start(rec) {
    this.start = rec;
    this.version = rec.version || 1;
    this.geometry = rec.geometry && typeof rec.geometry === "object" ? rec.geometry : null;
    this.nodes = (rec.nodes || []).map((n, id) => {
      const extra = n[3] && typeof n[3] === "object" ? n[3] : {};
      return { id, name: String(n[0]), cls: String(n[1]), parent: n[2], type: extra.type || n[1], described: !!n[3],
               params: extra.params && typeof extra.params === "object" ? extra.params : {},
               children: [], depth: 0 };
    });
    this.index = new Map(this.nodes.map((n) => [n.name, n.id]));
    for (const n of this.nodes) {
      const p = n.parent == null ? undefined : this.index.get(n.parent);
      if (p === undefined) { if (this.root < 0) this.root = n.id; } else this.nodes[p].children.push(n.id);
    }
    const setDepth = (id, d) => { this.nodes[id].depth = d; for (const c of this.nodes[id].children) setDepth(c, d + 1); };
    if (this.root >= 0) setDepth(this.root, 0);
    this.status = this.nodes.map(() => new Changes());
    this.feedback = this.nodes.map(() => new Changes());
  }

  _tick(rec) {
    const tick = this.t.length + 1;
    if (rec.tick !== tick) return;  // the server skips such a line too
    this.t.push(rec.t);
    this.est.push(rec.est || null);
    this.tru.push(rec.true || null);
    if (typeof rec.us === "number") this.us.push(tick, rec.us);
    const nodes = rec.nodes || {};
    let changed = false, failed = false;
    for (const name in nodes) {
      const id = this.index.get(name);
      if (id === undefined) continue;
      this.status[id].push(tick, nodes[name]);
      changed = true;
      if (nodes[name] === FAILURE) failed = true;
    }
    if (changed) this.changeTicks.push(tick);
    if (failed) this.failTicks.push(tick);
    const fb = rec.feedback || {};
    for (const name in fb) {
      const id = this.index.get(name);
      if (id !== undefined) this.feedback[id].push(tick, fb[name]);
    }
    const bb = rec.bb || {};
    for (const key in bb) {
      if (!this.bb.has(key)) this.bb.set(key, new Changes());
      this.bb.get(key).push(tick, bb[key]);
    }
  }

  _event(rec) {
    const ev = { tick: this.t.length + 1, t: rec.t, kind: String(rec.kind), rec };
    this.events.push(ev);
    this.kinds.set(ev.kind, (this.kinds.get(ev.kind) || 0) + 1);
    if (ev.kind === "field" && !this.field) this.field = rec;
    if (ev.kind === "plan" && Array.isArray(rec.points))
      this.plans.push({ tick: ev.tick, t: rec.t, points: rec.points, goal: Array.isArray(rec.goal) ? rec.goal : null });
    if (ev.kind === "goal_reached" && Array.isArray(rec.point)) this.reached.push({ tick: ev.tick, point: rec.point });
    if (ev.kind === "shot") { this.shots++; if (rec.hit) this.hits++; }
    if (ev.kind === "collision") this.collisions++;
  }

  _end(rec) {
    this.end = rec;
    const last = this.t.length;
    for (const ev of this.events) if (ev.tick > last) ev.tick = last;
  }

  // -- the state at a tick ------------------------------------------------------
  statusAt(id, tick) { return this.status[id].at(tick, "INVALID"); }
  feedbackAt(id, tick) { return this.feedback[id].at(tick, null)[0]; }
  timeAt(tick) { return tick > 0 ? this.t[tick - 1] : 0; }
  poseAt(which, tick) { return tick > 0 ? (which === "true" ? this.tru : this.est)[tick - 1] : null; }
  usAt(tick) { return this.us.at(tick, null)[0]; }

  /** The latest plan at `tick` whose goal is not reached yet: {points, goal}, or null. */
  planAt(tick) {
    let plan = null;
    for (const p of this.plans) { if (p.tick > tick) break; plan = p; }
    if (!plan || !plan.goal) return plan && plan.points.length ? plan : null;
    const done = this.reached.some((r) => r.tick >= plan.tick && r.tick <= tick &&
      Math.hypot(r.point[0] - plan.goal[0], r.point[1] - plan.goal[1]) < 1);
    return done ? null : plan;
  }

  /** [{key, value, since}] of the keys set at `tick`, sorted by key. */
  blackboardAt(tick) {
    const out = [];
    for (const [key, ch] of this.bb) {
      const [value, since] = ch.at(tick, null);
      if (value !== null) out.push({ key, value, since });
    }
    out.sort((a, b) => (a.key < b.key ? -1 : a.key > b.key ? 1 : 0));
    return out;
  }

  /** The last tick whose time is <= t (0 if none). */
  tickAtTime(t) { return lastAtOrBefore(this.t, t + 1e-9) + 1; }

  /** Index of the last event at or before `tick` (-1: none). */
  eventIndexAt(tick) {
    let lo = 0, hi = this.events.length - 1, best = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (this.events[mid].tick <= tick) { best = mid; lo = mid + 1; } else hi = mid - 1;
    }
    return best;
  }
}
