// A sweep's trials (api/sweep): result, reason, errors; a link to each trial
// whose trace the sweep kept.

import { el, num } from "./util.js";

const $ = (id) => document.getElementById(id);

function row(t) {
  const status = t.success ? "SUCCESS" : "FAILURE";
  return el("tr", { class: t.success ? "ok" : "failed", "data-seed": t.seed, "data-success": String(!!t.success) },
    el("td", { text: String(t.seed) }),
    el("td", {}, el("span", { class: `pill s-${status}`, text: t.success ? "success" : "failed" })),
    el("td", { class: "reason", text: t.reason || "", title: t.reason || "" }),
    el("td", { class: "num", text: t.pos_error_cm == null ? "–" : `${num(t.pos_error_cm, 2)} cm` }),
    el("td", { class: "num", text: t.head_error_deg == null ? "–" : `${num(t.head_error_deg, 2)}°` }),
    el("td", { class: "num", text: `${t.shots ?? 0} / ${t.hits ?? 0}` }),
    el("td", { class: "num", text: String(t.collisions ?? 0) }),
    el("td", { class: "num", text: t.sim_time_s == null ? "–" : `${num(t.sim_time_s, 1)} s` }),
    el("td", {}, t.trace ? el("a", { class: "open", href: t.trace, text: "open ›" })
                         : el("span", { class: "none", text: "no trace kept" })));
}

async function main() {
  const resp = await fetch("api/sweep", { cache: "no-store" });
  const s = await resp.json();
  if (!resp.ok) { $("banner").textContent = s.error; $("banner").hidden = false; $("banner").classList.add("bad"); return; }
  const n = s.trials.length, ok = s.trials.filter((t) => t.success).length;
  document.title = `${s.mission} sweep · iStallion monitor`;
  $("w-mission").textContent = `${s.mission} · sweep of ${n}`;
  $("w-rate").textContent = `${ok}/${n} succeeded`;
  $("w-rate").className = `pill big s-${ok === n ? "SUCCESS" : "FAILURE"}`;
  $("w-command").textContent = s.command || "";
  const rows = s.trials.map(row);
  $("w-trials").replaceChildren(...rows);
  const filter = () => {
    const only = $("w-failed").checked;
    let shown = 0;
    for (const r of rows) { r.hidden = only && r.dataset.success === "true"; if (!r.hidden) shown++; }
    $("w-count").textContent = `${shown} shown · ${s.trials.filter((t) => t.trace).length} with a trace`;
  };
  $("w-failed").addEventListener("change", filter);
  filter();
  document.body.dataset.ready = "1";
}

main().catch((err) => { $("banner").textContent = `cannot list the sweep: ${err.message}`; $("banner").hidden = false; });
