// The timeline: play/pause, speed, scrub, step, jumps, and a strip of marks
// (status changes, failures, shots, collisions, goals) above the slider.

import { svg } from "./util.js";

const MARKS = [
  ["change", (t) => t.changeTicks],
  ["goal", (t) => t.events.filter((e) => e.kind === "goal_reached").map((e) => e.tick)],
  ["shot", (t) => t.events.filter((e) => e.kind === "shot").map((e) => e.tick)],
  ["collision", (t) => t.events.filter((e) => e.kind === "collision").map((e) => e.tick)],
  ["failure", (t) => t.failTicks],
];

export class Timeline {
  constructor(root, handlers) {
    this.root = root;
    const $ = (id) => root.querySelector(`#${id}`);
    this.slider = $("tl-slider");
    this.marks = $("tl-marks");
    this.tickEl = root.querySelector('[data-role="tick"]');
    this.total = $("tl-total");
    this.time = $("tl-time");
    this.play = $("tl-play");
    this.speed = $("tl-speed");
    this.slider.addEventListener("input", () => handlers.scrub(Number(this.slider.value)));
    for (const [id, name] of [["tl-start", "start"], ["tl-back", "back"], ["tl-step", "step"], ["tl-end", "end"],
                              ["tl-prev-ev", "prevEvent"], ["tl-next-ev", "nextEvent"],
                              ["tl-next-change", "nextChange"], ["tl-next-fail", "nextFailure"]])
      $(id).addEventListener("click", () => handlers[name]());
    this.play.addEventListener("click", () => handlers.toggle());
    this.speed.addEventListener("change", () => handlers.speed(Number(this.speed.value)));
    this.marked = "";
  }

  setRange(n) {
    if (Number(this.slider.max) !== n) this.slider.max = String(n);
    this.total.textContent = String(n);
  }

  setTick(tick, t) {
    if (Number(this.slider.value) !== tick) this.slider.value = String(tick);
    this.tickEl.textContent = String(tick);
    this.time.textContent = t.toFixed(2);
    this.slider.style.setProperty("--pos", `${(100 * tick) / Math.max(1, Number(this.slider.max))}%`);
  }

  setPlaying(playing) {
    this.play.textContent = playing ? "❚❚" : "▶";
    this.play.title = playing ? "pause (space)" : "play (space)";
    this.play.classList.toggle("on", playing);
  }

  /** The strip above the slider (redrawn when the trace grows). */
  drawMarks(trace) {
    const n = Math.max(1, trace.ticks);
    const key = `${n}|${trace.events.length}|${trace.changeTicks.length}`;
    if (key === this.marked) return;
    this.marked = key;
    this.marks.setAttribute("viewBox", `0 0 ${n} 10`);
    this.marks.replaceChildren();
    for (const [cls, ticks] of MARKS) {
      const d = ticks(trace).map((tk) => `M${tk - 0.5},0v10`).join("");
      if (d) this.marks.append(svg("path", { class: `mark m-${cls}`, d }));
    }
  }

  flash(button, message) {
    const b = this.root.querySelector(`#${button}`);
    b.classList.add("nothing");
    b.dataset.msg = message;
    setTimeout(() => b.classList.remove("nothing"), 900);
  }
}
