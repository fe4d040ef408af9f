// Small helpers shared by the monitor's views. No dependencies.

export const SVG_NS = "http://www.w3.org/2000/svg";

/** An HTML element: el("div", {class: "x", dataset: {a: 1}}, child, "text"). */
export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  setAttrs(e, attrs);
  for (const c of children) if (c != null) e.append(c);
  return e;
}

/** An SVG element, attributes as given. */
export function svg(tag, attrs = {}, ...children) {
  const e = document.createElementNS(SVG_NS, tag);
  setAttrs(e, attrs);
  for (const c of children) if (c != null) e.append(c);
  return e;
}

function setAttrs(e, attrs) {
  for (const [k, v] of Object.entries(attrs)) {
    if (v == null || v === false) continue;
    if (k === "dataset") Object.assign(e.dataset, v);
    else if (k === "text") e.textContent = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? "" : v);
  }
}

/** Index of the last element of the sorted array `a` that is <= x (-1: none). */
export function lastAtOrBefore(a, x) {
  let lo = 0, hi = a.length - 1, best = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (a[mid] <= x) { best = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return best;
}

/** The first element of sorted `a` greater than x, or null. */
export function firstAfter(a, x) {
  const i = lastAtOrBefore(a, x) + 1;
  return i < a.length ? a[i] : null;
}

/** The last element of sorted `a` less than x, or null. */
export function lastBefore(a, x) {
  const i = lastAtOrBefore(a, x - 1e-9);
  return i >= 0 ? a[i] : null;
}

export function num(v, digits = 1) {
  return typeof v === "number" && isFinite(v) ? v.toFixed(digits) : "–";
}

/** A value as short text: numbers rounded, lists and maps as compact JSON. */
export function short(v, max = 90) {
  let s;
  if (typeof v === "number") s = Number.isInteger(v) ? String(v) : String(Math.round(v * 1e4) / 1e4);
  else if (typeof v === "string") s = v;
  else s = JSON.stringify(v, (k, x) => (typeof x === "number" && !Number.isInteger(x) ? Math.round(x * 100) / 100 : x));
  return s.length > max ? s.slice(0, max - 1) + "…" : s;
}

export function clamp(x, lo, hi) {
  return Math.max(lo, Math.min(hi, x));
}
