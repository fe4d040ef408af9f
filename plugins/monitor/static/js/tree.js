// The behaviour tree, laid out as a tree (root on the left, children to its
// right, one row per leaf), every node coloured by its status at the current
// tick; the running branch highlighted; subtrees collapsible; details on
// hover (pinned on click). Each node's element carries data-node-id (its index
// in the trace's `nodes`) and data-status: the page's contract (docs/monitor.md).

import { el, svg, short } from "./util.js";

const NODE_W = 188, NODE_H = 38, COL_GAP = 30, ROW_GAP = 8, PAD = 14;
const BIG_TREE = 60;          // more nodes than this: open with the idle subtrees collapsed
const ZOOM_MIN = 0.4, ZOOM_MAX = 1.6, ZOOM_READABLE = 0.75;

const ICONS = [
  [/sequence/i, "→", "sequence"], [/selector|fallback/i, "?", "selector"], [/parallel/i, "⇉", "parallel"],
  [/repeat/i, "↻", "decorator"], [/retry/i, "↺", "decorator"], [/timeout/i, "◷", "decorator"],
  [/invert/i, "¬", "decorator"], [/guard|condition|check/i, "◆", "condition"], [/oneshot|one_shot/i, "1", "decorator"],
  [/success|failure|running/i, "•", "decorator"],
];

function icon(node) {
  for (const [re, glyph, kind] of ICONS) if (re.test(node.cls) || re.test(node.type)) {
    if (kind === "decorator" && !node.children.length) break;
    return [glyph, kind];
  }
  return node.children.length ? ["◇", "decorator"] : ["", "action"];
}

export class TreeView {
  constructor(host, tip, onPick, footer) {
    this.host = host;
    this.footer = footer;
    this.zoom = 1;
    this.tip = tip;
    this.onPick = onPick;
    this.collapsed = new Set();
    this.pinned = -1;
    this.hover = -1;
    this.trace = null;
    this.tick = 0;
  }

  /** Build the elements for a trace (once per trace), shown at `tick`. */
  build(trace, tick) {
    this.trace = trace;
    this.tick = tick;
    this.collapsed.clear();
    this.host.replaceChildren();
    this.edges = svg("svg", { class: "edges" });
    this.canvas = el("div", { class: "tree-canvas" }, this.edges);
    this.host.append(this.canvas);
    this.els = trace.nodes.map((n) => this._nodeEl(n));
    this.canvas.append(...this.els);
    this.edgeEls = trace.nodes.map((n) => {
      if (n.id === trace.root || !trace.index.has(n.parent)) return null;
      const p = svg("path", { class: "edge", "data-child": n.id });
      this.edges.append(p);
      return p;
    });
    this.shown = trace.nodes.map(() => "");
    if (trace.nodes.length > BIG_TREE) this.collapseIdle(); else this.layout();
    this.fit();
  }

  setZoom(z) {
    this.zoom = Math.max(ZOOM_MIN, Math.min(ZOOM_MAX, z));
    this.canvas.style.zoom = String(this.zoom);
  }

  /** The zoom that shows the whole (expanded part of the) tree, never below readable size. */
  fit() {
    const w = this.host.clientWidth - 4, h = this.host.clientHeight - 4;
    const cw = parseFloat(this.canvas.style.width) || 1, ch = parseFloat(this.canvas.style.height) || 1;
    if (w > 0 && h > 0) this.setZoom(Math.max(ZOOM_READABLE, Math.min(1.25, w / cw, h / ch)));
  }

  _nodeEl(n) {
    const [glyph, kind] = icon(n);
    const fold = n.children.length
      ? el("button", { class: "fold", title: "collapse / expand this subtree", text: "−",
                       onclick: (e) => { e.stopPropagation(); this.toggle(n.id); } })
      : null;
    const node = el("div", { class: `node k-${kind}`, "data-node-id": n.id, "data-status": "INVALID",
                             "data-depth": n.depth, tabindex: "-1" },
      glyph ? el("span", { class: "icon", text: glyph }) : null,
      el("span", { class: "label" },
        el("span", { class: "name", text: n.name }),
        el("span", { class: "sub" }, el("span", { class: "type", text: n.type }), el("span", { class: "fb" }))),
      el("span", { class: "hidden-count" }),
      fold);
    node.addEventListener("mouseenter", () => { this.hover = n.id; this._showTip(); });
    node.addEventListener("mouseleave", () => { this.hover = -1; this._showTip(); });
    node.addEventListener("click", () => { this.pinned = this.pinned === n.id ? -1 : n.id; this._showTip(); this.onPick(n.id); });
    return node;
  }

  toggle(id) {
    if (this.collapsed.has(id)) this.collapsed.delete(id); else this.collapsed.add(id);
    this.layout();
  }

  expandAll() { this.collapsed.clear(); this.layout(); }

  /** Collapse every subtree that holds no running node at the current tick. */
  collapseIdle() {
    const t = this.trace;
    this.collapsed.clear();
    const busy = (id) => t.statusAt(id, this.tick)[0] === "RUNNING";
    const visit = (id) => {
      const n = t.nodes[id];
      if (!n.children.length) return busy(id);
      let any = busy(id);
      for (const c of n.children) any = visit(c) || any;
      if (!any && id !== t.root) this.collapsed.add(id);
      return any;
    };
    if (t.root >= 0) visit(t.root);
    this.layout();
  }

  /** Positions: one row per visible leaf, a parent centred on its children. */
  layout() {
    const t = this.trace;
    if (!t || t.root < 0) return;
    let row = 0, maxDepth = 0;
    const pos = new Array(t.nodes.length).fill(null);
    const place = (id, depth) => {
      const n = t.nodes[id];
      maxDepth = Math.max(maxDepth, depth);
      const kids = this.collapsed.has(id) ? [] : n.children;
      if (!kids.length) pos[id] = { x: depth, y: row++ };
      else {
        for (const c of kids) place(c, depth + 1);
        pos[id] = { x: depth, y: (pos[kids[0]].y + pos[kids[kids.length - 1]].y) / 2 };
      }
    };
    place(t.root, 0);
    this.pos = pos;
    const px = (p) => [PAD + p.x * (NODE_W + COL_GAP), PAD + p.y * (NODE_H + ROW_GAP)];
    t.nodes.forEach((n, id) => {
      const e = this.els[id];
      if (!pos[id]) { e.classList.add("gone"); return; }
      const [x, y] = px(pos[id]);
      e.classList.remove("gone");
      e.style.transform = `translate(${x}px, ${y}px)`;
      const folded = this.collapsed.has(id);
      e.classList.toggle("folded", folded);
      e.querySelector(".hidden-count").textContent = folded ? `+${this._count(id) - 1}` : "";
      const f = e.querySelector(".fold");
      if (f) f.textContent = folded ? "+" : "−";
    });
    this.edgeEls.forEach((p, id) => {
      if (!p) return;
      const parent = t.index.get(t.nodes[id].parent);
      if (!pos[id]) { p.setAttribute("d", ""); return; }
      const [x1, y1] = px(pos[parent]), [x2, y2] = px(pos[id]);
      const sx = x1 + NODE_W, sy = y1 + NODE_H / 2, ex = x2, ey = y2 + NODE_H / 2, mx = (sx + ex) / 2;
      p.setAttribute("d", `M${sx},${sy} C${mx},${sy} ${mx},${ey} ${ex},${ey}`);
    });
    const w = PAD * 2 + (maxDepth + 1) * NODE_W + maxDepth * COL_GAP, h = PAD * 2 + row * (NODE_H + ROW_GAP);
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
    this.edges.setAttribute("width", w);
    this.edges.setAttribute("height", h);
    this.shown.fill("");
    this.visible = pos.filter(Boolean).length;
    this.render(this.tick, true);
  }

  _count(id) {
    let n = 1;
    for (const c of this.trace.nodes[id].children) n += this._count(c);
    return n;
  }

  /** Statuses at `tick`; the running branch's edges highlighted. */
  render(tick, force = false) {
    const t = this.trace;
    if (!t) return;
    this.tick = tick;
    let running = 0, failed = 0;
    t.nodes.forEach((n, id) => {
      const [status, since] = t.statusAt(id, tick);
      if (status === "RUNNING") running++;
      else if (status === "FAILURE") failed++;
      const fb = t.feedbackAt(id, tick);
      const key = `${status}|${since === tick}|${fb}`;
      if (!force && this.shown[id] === key) return;
      this.shown[id] = key;
      const e = this.els[id];
      e.dataset.status = status;
      e.classList.toggle("just", since === tick && tick > 0);
      e.querySelector(".fb").textContent = fb ? ` · ${fb}` : "";
      const edge = this.edgeEls[id];
      if (edge) edge.setAttribute("class", `edge s-${status}`);
    });
    if (this.footer) {
      const hidden = t.nodes.length - this.visible;
      this.footer.textContent = `${t.nodes.length} nodes${hidden ? ` (${hidden} folded)` : ""} · ${running} running` +
        (failed ? ` · ${failed} failed` : "");
    }
    this._showTip();
  }

  /** The deepest running node in view (scrolled to by the “running” button). */
  scrollToRunning() {
    const t = this.trace;
    let best = -1;
    for (const n of t.nodes) if (this.pos[n.id] && t.statusAt(n.id, this.tick)[0] === "RUNNING" &&
                                  (best < 0 || n.depth > t.nodes[best].depth)) best = n.id;
    if (best >= 0) this.els[best].scrollIntoView({ block: "center", inline: "center", behavior: "smooth" });
  }

  _showTip() {
    const id = this.hover >= 0 ? this.hover : this.pinned;
    if (id < 0 || !this.trace) { this.tip.hidden = true; return; }
    const t = this.trace, n = t.nodes[id];
    const [status, since] = t.statusAt(id, this.tick);
    const fb = t.feedbackAt(id, this.tick);
    const params = Object.entries(n.params);
    const rows = [
      el("div", { class: "tip-head" }, el("b", { text: n.name }), el("span", { class: `pill s-${status}`, text: status })),
      el("div", { class: "tip-type", text: n.type === n.cls ? n.cls : `${n.type} · ${n.cls}` }),
      el("div", { class: "tip-since", text: since ? `since tick ${since} (t ${t.timeAt(since).toFixed(2)} s)` : "never ticked yet" }),
      params.length
        ? el("table", { class: "tip-params" }, ...params.map(([k, v]) => el("tr", {}, el("th", { text: k }), el("td", { text: short(v, 60) }))))
        : el("div", { class: "tip-none", text: n.described ? "no parameters" : "parameters: not in this trace" }),
      el("div", { class: "tip-fb", text: fb ? `feedback: ${fb}` : (t.version < 2 ? "feedback: not in this trace (format 1)" : "no feedback") })];
    if (this.pinned === id) rows.push(el("div", { class: "tip-hint", text: "pinned: click the node again to unpin" }));
    this.tip.replaceChildren(...rows);
    const r = this.els[id].getBoundingClientRect();
    this.tip.hidden = false;
    const tw = this.tip.offsetWidth, th = this.tip.offsetHeight;
    let x = r.right + 10, y = r.top;
    if (x + tw > window.innerWidth - 8) x = Math.max(8, r.left - tw - 10);
    if (y + th > window.innerHeight - 8) y = Math.max(8, window.innerHeight - th - 8);
    this.tip.style.left = `${x}px`;
    this.tip.style.top = `${y}px`;
  }
}
