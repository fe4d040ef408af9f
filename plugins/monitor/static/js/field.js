// The field, drawn to scale in centimetres from the simulator's `field` event
// (walls, gridlines, obstacles, targets, start corner, launch point), with the
// true and estimated poses and paths up to the current tick, the shots (line of
// fire, landing point, hit or miss), collisions and goal points reached.
// Without a field event (a real robot) the view fits what the trace shows.
// The robots carry data-role="robot-true" / "robot-est" and data-x-cm,
// data-y-cm, data-theta-deg: the page's contract (docs/monitor.md).

import { svg, lastAtOrBefore } from "./util.js";

const ROBOT_W = 16, ROBOT_L = 18;   // cm: an EV3-class robot, to scale
const MIN_STEP_CM = 0.4;            // path points closer than this are merged
const CONE_HALF_DEG = 15;           // the ultrasonic cone (the simulator's default model)
const NO_ECHO_CM = 255;             // a reading this large: nothing seen
const FLIGHT_S = 0.6;               // how long a ball is drawn flying after its shot
// where the sensors sit when the trace gives no geometry (the default robot), cm
const DEFAULT_GEOMETRY = { ultrasonic_offset_cm: 8, colour_behind_cm: 5, colour_separation_cm: 12 };

const CHUNK = 150;                  // path points per polyline: a live run redraws only the last one

/** A path's points (x, y) with the tick each was reached, merged when closer than MIN_STEP_CM,
 *  as SVG text (field y up, SVG y down: H - y). */
class PathPoints {
  constructor(H) { this.H = H; this.ticks = []; this.xy = []; this.text = []; this.fed = 0; }
  extend(poses) {
    for (let i = this.fed; i < poses.length; i++) {
      const p = poses[i];
      if (!p) continue;
      const n = this.xy.length;
      if (n && Math.hypot(p[0] - this.xy[n - 2], p[1] - this.xy[n - 1]) < MIN_STEP_CM) continue;
      this.ticks.push(i + 1);
      this.xy.push(p[0], p[1]);
      this.text.push(this.svgText(p));
    }
    this.fed = poses.length;
  }
  svgText(p) { return `${p[0].toFixed(1)},${(this.H - p[1]).toFixed(1)}`; }
}

/** A path drawn up to a tick, in polylines of CHUNK points. Following a live run, only the
 *  last polyline changes, so the browser repaints a small part of the field rather than the
 *  whole path. Several lines may draw the same points (the true path and its ghost). */
class PathLine {
  constructor(layer, cls, points) {
    this.layer = layer; this.cls = cls; this.points = points;
    this.lines = []; this.shown = [];   // polylines, and the text each shows now
  }
  /** Show the path up to `tick`, ending at `last` (the pose at that tick, or null). */
  render(tick, last) {
    const pts = this.points, n = lastAtOrBefore(pts.ticks, tick) + 1;
    const tail = last ? pts.svgText(last) : null;
    const count = Math.max(1, Math.ceil((n + (tail ? 1 : 0)) / CHUNK));
    for (let k = 0; k < Math.max(count, this.lines.length); k++) {
      // chunk k: points [k*CHUNK, (k+1)*CHUNK], sharing its first point with chunk k-1's last
      let text = "";
      if (k < count) {
        const head = pts.text.slice(k * CHUNK, Math.min(n, (k + 1) * CHUNK + 1));
        if (tail && (k + 1) * CHUNK >= n) head.push(tail);
        text = head.join(" ");
      }
      if (k >= this.lines.length) {
        this.lines.push(svg("polyline", { class: `path ${this.cls}` }));
        this.shown.push(null);
        this.layer.append(this.lines[k]);
      }
      if (this.shown[k] !== text) { this.lines[k].setAttribute("points", text); this.shown[k] = text; }
    }
  }
  remove() { for (const line of this.lines) line.remove(); }
}

function robotGlyph(role, cls) {
  const w = ROBOT_W, l = ROBOT_L, front = -l * 0.6;
  return svg("g", { "data-role": role, class: `robot ${cls}` },
    svg("circle", { class: "halo", r: 17 }),
    svg("rect", { class: "wheel", x: -w / 2 - 2.4, y: -4.5, width: 2.8, height: 9, rx: 1.2 }),
    svg("rect", { class: "wheel", x: w / 2 - 0.4, y: -4.5, width: 2.8, height: 9, rx: 1.2 }),
    svg("rect", { class: "chassis", x: -w / 2, y: front, width: w, height: l, rx: 3.5 }),
    svg("path", { class: "nose", d: `M0,${front + 2.5} L${w / 2 - 3},${front + 9} L0,${front + 6.5} L${-w / 2 + 3},${front + 9} Z` }),
    svg("circle", { class: "axle", r: 1.3 }));
}

/** True when a point (cm) lies on one of the field's gridlines. */
function onGridline(x, y, f) {
  const tile = f.tile_cm || 30.48, half = (f.gridline_width_cm || 1) / 2 + 0.5;
  const near = (v, n) => { const k = Math.round(v / tile); return k >= 1 && k <= n - 1 && Math.abs(v - k * tile) <= half; };
  const [w, h] = f.size_cm || [0, 0];
  return near(x, Math.round(w / tile)) || near(y, Math.round(h / tile));
}

export class FieldView {
  constructor(host, readout) {
    this.host = host;
    this.readout = readout;
  }

  build(trace) {
    this.trace = trace;
    this.paths = null;  // made with the floor: their text depends on its height
    this.host.replaceChildren();
    this.layers = {};
    for (const name of ["floor", "grid", "things", "plan", "shots", "paths", "marks", "sensors", "robots"]) {
      this.layers[name] = svg("g", { class: `layer-${name}` });
      this.host.append(this.layers[name]);
    }
    // the ghost (the whole run's true path) under the paths so far
    for (const name of ["ghost", "true", "est"]) this.layers.paths.append(svg("g", { "data-path": name }));
    this.est = robotGlyph("robot-est", "est");
    this.tru = robotGlyph("robot-true", "true");
    this.layers.robots.append(this.est, this.tru);
    this._buildSensors();
    this.drawn = { field: null, events: 0 };
    this.grow();
  }

  /** New records arrived: extend the paths and, when the extent changes, redraw the floor. */
  grow() {
    const t = this.trace;
    const box = this._extent();
    const key = box.join(",");
    if (this.drawn.field !== key) {
      this.drawn.field = key;
      this.box = box;
      this._drawFloor();
      if (this.paths) for (const path of Object.values(this.paths)) path.remove();
      const layer = (name) => this.layers.paths.querySelector(`[data-path=${name}]`);
      this.points = { true: new PathPoints(this.H), est: new PathPoints(this.H) };
      this.paths = { ghost: new PathLine(layer("ghost"), "path-ghost", this.points.true),
                     true: new PathLine(layer("true"), "path-true", this.points.true),
                     est: new PathLine(layer("est"), "path-est", this.points.est) };
      for (const layer of [this.layers.shots, this.layers.marks]) layer.replaceChildren();
      this.drawn.events = 0;
    }
    this.points.true.extend(t.tru);
    this.points.est.extend(t.est);
    this._drawMarks();
    // the whole run's true path, faint: where the robot is going
    this.paths.ghost.render(t.ticks, null);
  }

  _extent() {
    const f = this.trace.field;
    if (f && Array.isArray(f.size_cm)) return [0, 0, f.size_cm[0], f.size_cm[1]];
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (const poses of [this.trace.tru, this.trace.est]) for (const p of poses) if (p) {
      x0 = Math.min(x0, p[0]); y0 = Math.min(y0, p[1]); x1 = Math.max(x1, p[0]); y1 = Math.max(y1, p[1]);
    }
    if (!isFinite(x0)) return [0, 0, 200, 200];
    const step = 50, pad = 30, min = 200;  // at least 2 m across: a robot stays robot-sized
    const grow = (a, b) => { const extra = Math.max(0, min - (b - a)) / 2; return [a - extra, b + extra]; };
    [x0, x1] = grow(x0 - pad, x1 + pad);
    [y0, y1] = grow(y0 - pad, y1 + pad);
    return [Math.floor(x0 / step) * step, Math.floor(y0 / step) * step, Math.ceil(x1 / step) * step, Math.ceil(y1 / step) * step];
  }

  _drawFloor() {
    const [x0, y0, x1, y1] = this.box, f = this.trace.field;
    const H = this.H = y1;  // field y up -> SVG y down: sy = H - y
    const margin = 14;
    this.host.setAttribute("viewBox", `${x0 - margin} ${-margin} ${x1 - x0 + 2 * margin} ${y1 - y0 + 2 * margin}`);
    const floor = this.layers.floor, grid = this.layers.grid, things = this.layers.things;
    floor.replaceChildren(); grid.replaceChildren(); things.replaceChildren();
    floor.append(svg("rect", { class: f ? "floor" : "floor unknown", x: x0, y: H - y1, width: x1 - x0, height: y1 - y0 }));
    if (!f) {
      for (let x = x0; x <= x1; x += 10) grid.append(svg("line", { class: x % 50 ? "fine" : "coarse", x1: x, x2: x, y1: H - y0, y2: H - y1 }));
      for (let y = y0; y <= y1; y += 10) grid.append(svg("line", { class: y % 50 ? "fine" : "coarse", y1: H - y, y2: H - y, x1: x0, x2: x1 }));
      grid.append(svg("text", { class: "note", x: x0 + 3, y: H - y1 - 4, "font-size": (x1 - x0) / 45,
                                text: "no field in this trace · 10 cm grid" }));
      return;
    }
    this._drawField(f, H);
  }

  _drawField(f, H) {
    const [W] = f.size_cm, tile = f.tile_cm || 30.48, lw = f.gridline_width_cm || 1;
    const grid = this.layers.grid, things = this.layers.things, floor = this.layers.floor;
    const corner = f.start_corner ?? 0;
    const cx = corner === 1 || corner === 2 ? W - tile : 0, cy = corner >= 2 ? H - tile : 0;
    floor.append(svg("rect", { class: "start-tile", x: cx, y: H - cy - tile, width: tile, height: tile }));
    floor.append(svg("text", { class: "start-label", x: cx + tile / 2, y: H - cy - tile / 2 + 3, text: "start" }));
    for (let x = tile; x < W - 1e-6; x += tile) grid.append(svg("rect", { class: "gridline", x: x - lw / 2, y: 0, width: lw, height: H }));
    for (let y = tile; y < H - 1e-6; y += tile) grid.append(svg("rect", { class: "gridline", y: H - y - lw / 2, x: 0, height: lw, width: W }));
    grid.append(svg("rect", { class: "wall", x: -2.5, y: -2.5, width: W + 5, height: H + 5 }));
    for (const ob of f.obstacles || []) {
      const [x, y] = ob.center;
      if (ob.kind === "cylinder") things.append(svg("circle", { class: "obstacle", cx: x, cy: H - y, r: ob.radius_cm }));
      else {
        const [w, h] = ob.size_cm;
        things.append(svg("rect", { class: "obstacle", x: -w / 2, y: -h / 2, width: w, height: h,
                                    transform: `translate(${x},${H - y}) rotate(${ob.angle_deg || 0})` }));
      }
    }
    for (const tg of f.targets || []) {
      const [x, y] = tg.center, r = tg.radius_cm;
      for (const [k, cls] of [[1, "ring-a"], [0.66, "ring-b"], [0.33, "ring-a"]])
        things.append(svg("circle", { class: `target ${cls}`, cx: x, cy: H - y, r: r * k }));
    }
    if (Array.isArray(f.launch_point)) {
      const [x, y] = f.launch_point;
      things.append(svg("path", { class: "launch", d: `M${x - 5},${H - y} h10 M${x},${H - y - 5} v10` }));
    }
  }

  /** Markers for the events drawn so far (shots, collisions, goals); shown up to the tick in render(). */
  _drawMarks() {
    const t = this.trace, H = this.H;
    for (let i = this.drawn.events; i < t.events.length; i++) {
      const ev = t.events[i], r = ev.rec;
      let g = null;
      if (ev.kind === "shot" && Array.isArray(r.from) && Array.isArray(r.landed)) {
        const [fx, fy] = r.from, [lx, ly] = r.landed;
        g = svg("g", { class: `shot ${r.hit ? "hit" : "miss"}` },
          svg("line", { x1: fx, y1: H - fy, x2: lx, y2: H - ly }),
          svg("circle", { cx: lx, cy: H - ly, r: 3.2 }));
        this.layers.shots.append(g);
      } else if (ev.kind === "collision" && typeof r.x === "number") {
        g = svg("g", { class: "collision", transform: `translate(${r.x},${H - r.y})` },
          svg("circle", { r: 6 }), svg("path", { d: "M-3.5,-3.5 L3.5,3.5 M3.5,-3.5 L-3.5,3.5" }));
        this.layers.marks.append(g);
      } else if (ev.kind === "goal_reached" && Array.isArray(r.point)) {
        const [x, y] = r.point;
        g = svg("g", { class: "goal", transform: `translate(${x},${H - y})` },
          svg("path", { d: "M0,-5 L5,0 L0,5 L-5,0 Z" }));
        this.layers.marks.append(g);
      }
      if (g) { g.dataset.tick = ev.tick; g.dataset.kind = ev.kind; }
    }
    this.drawn.events = t.events.length;
    this.lastShown = -1;
  }

  render(tick) {
    const t = this.trace, H = this.H;
    const tru = t.poseAt("true", tick), est = t.poseAt("est", tick);
    this.paths.true.render(tick, tru);
    this.paths.est.render(tick, est);
    for (const [g, p] of [[this.tru, tru], [this.est, est]]) {
      if (!p) { g.setAttribute("visibility", "hidden"); delete g.dataset.xCm; delete g.dataset.yCm; delete g.dataset.thetaDeg; continue; }
      g.setAttribute("visibility", "visible");
      g.setAttribute("transform", `translate(${p[0]},${H - p[1]}) rotate(${p[2]})`);
      g.dataset.xCm = p[0]; g.dataset.yCm = p[1]; g.dataset.thetaDeg = p[2];
    }
    if (this.lastShown !== tick) {
      for (const layer of [this.layers.shots, this.layers.marks])
        for (const g of layer.children) g.style.display = Number(g.dataset.tick) <= tick ? "" : "none";
      this.lastShown = tick;
    }
    this._renderSensors(tick, tru || est);
    this._renderPlan(tick, est || tru);
    this._renderFlight(t.timeAt(tick));
    this._readout(tru, est);
  }

  // -- sensors, plan, balls in flight ------------------------------------------------
  _buildSensors() {
    const g = this.trace.geometry || DEFAULT_GEOMETRY;
    this.geo = { us: g.ultrasonic_offset_cm ?? 8, behind: g.colour_behind_cm ?? 5, sep: g.colour_separation_cm ?? 12 };
    this.cone = svg("path", { class: "cone", "data-role": "ultrasonic" });
    this.colour = ["left", "right"].map((side) => svg("rect", { class: "colour-sensor", "data-role": `colour-${side}`,
                                                                 width: 3, height: 3, x: -1.5, y: -1.5 }));
    this.sensorGroup = svg("g", { class: "sensors" }, this.cone, ...this.colour);
    this.layers.sensors.append(this.sensorGroup);
    this.planLine = svg("polyline", { class: "plan-path", "data-role": "plan" });
    this.goalMark = svg("circle", { class: "plan-goal", "data-role": "goal", r: 6 });
    this.layers.plan.append(this.planLine, this.goalMark);
    this.balls = svg("g", { class: "balls" });
    this.layers.robots.append(this.balls);
  }

  /** The ultrasonic cone with its reading and the colour sensors, on the robot that senses. */
  _renderSensors(tick, pose) {
    const us = this.trace.usAt(tick);
    if (!pose) { this.sensorGroup.setAttribute("visibility", "hidden"); return; }
    this.sensorGroup.setAttribute("visibility", "visible");
    const H = this.H, { us: off, behind, sep } = this.geo;
    this.sensorGroup.setAttribute("transform", `translate(${pose[0]},${H - pose[1]}) rotate(${pose[2]})`);
    if (us === null) this.cone.setAttribute("d", "");
    else {
      const r = Math.min(us, NO_ECHO_CM), a = (CONE_HALF_DEG * Math.PI) / 180;
      const sx = r * Math.sin(a), sy = -off - r * Math.cos(a);
      this.cone.setAttribute("d", `M0,${-off} L${-sx},${sy} A${r},${r} 0 0 1 ${sx},${sy} Z`);
      this.cone.classList.toggle("no-echo", us >= NO_ECHO_CM);
      this.cone.dataset.cm = us;
    }
    const f = this.trace.field, rad = (pose[2] * Math.PI) / 180;
    this.colour.forEach((rect, i) => {
      const lx = (i ? 1 : -1) * sep / 2;   // left, then right of the robot
      rect.setAttribute("transform", `translate(${lx},${behind})`);
      // the sensor over a gridline (field frame): x = pose + rotated offset
      const x = pose[0] + lx * Math.cos(rad) - behind * Math.sin(rad);
      const y = pose[1] - lx * Math.sin(rad) - behind * Math.cos(rad);
      rect.classList.toggle("on-line", !!f && onGridline(x, y, f));
    });
  }

  /** The plan the current trip drives, to its goal. */
  _renderPlan(tick, pose) {
    const plan = this.trace.planAt(tick), H = this.H;
    if (!plan) { this.planLine.setAttribute("points", ""); this.goalMark.setAttribute("visibility", "hidden"); return; }
    const pts = (pose ? [[pose[0], pose[1]]] : []).concat(plan.points);
    this.planLine.setAttribute("points", pts.map((p) => `${p[0].toFixed(1)},${(H - p[1]).toFixed(1)}`).join(" "));
    const goal = plan.goal || plan.points[plan.points.length - 1];
    this.goalMark.setAttribute("visibility", "visible");
    this.goalMark.setAttribute("cx", goal[0]);
    this.goalMark.setAttribute("cy", H - goal[1]);
    this.goalMark.dataset.xCm = goal[0]; this.goalMark.dataset.yCm = goal[1];
  }

  /** Balls between their shot and their landing, at the current time. */
  _renderFlight(now) {
    const H = this.H, out = [];
    for (const ev of this.trace.events) {
      if (ev.kind !== "shot" || ev.t > now || now >= ev.t + FLIGHT_S) continue;
      const r = ev.rec;
      if (!Array.isArray(r.from) || !Array.isArray(r.landed)) continue;
      const u = (now - ev.t) / FLIGHT_S, x = r.from[0] + u * (r.landed[0] - r.from[0]), y = r.from[1] + u * (r.landed[1] - r.from[1]);
      out.push(svg("circle", { class: "ball", "data-role": "ball", cx: x, cy: H - y, r: 2.2 + 2 * Math.sin(Math.PI * u) }));
    }
    this.balls.replaceChildren(...out);
  }

  _readout(tru, est) {
    const fmt = (p) => (p ? `(${p[0].toFixed(1)}, ${p[1].toFixed(1)}) ${p[2].toFixed(1)}°` : "–");
    let err = "";
    if (tru && est) {
      const d = Math.hypot(tru[0] - est[0], tru[1] - est[1]);
      const dh = Math.abs(((tru[2] - est[2] + 540) % 360) - 180);
      err = ` · error ${d.toFixed(1)} cm, ${dh.toFixed(1)}°`;
    }
    this.readout.replaceChildren();
    this.readout.append(
      Object.assign(document.createElement("span"), { className: "r-true", textContent: `true ${fmt(tru)}` }),
      Object.assign(document.createElement("span"), { className: "r-est", textContent: `est ${fmt(est)}` }),
      err.slice(3));
  }
}
