"""trajectory.png: the field, the true and estimated paths, shots and collisions.

history = {
  "true": [[t, x, y, theta], ...],   # ground truth (cm, deg)
  "est":  [[t, x, y, theta], ...],   # the odometer's estimate
  "shots": [{"from": [x, y], "landed": [x, y], "hit": bool}, ...],
  "collisions": [{"x": ..., "y": ...}, ...],
  "title": str,
}
Every key is optional. When the paths stay within a small part of the field
(a localization, say), a zoomed inset of them is added where it hides least.
"""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

from .field import Box, Field  # noqa: E402

TRUE_COLOUR = "#1f5fbf"     # blue
EST_COLOUR = "#e07b00"      # orange
START_COLOUR = "#2ca02c"    # green
SHOT_COLOUR = "#7a3fa0"     # purple
HIT_COLOUR = "#1a9e3a"      # green
MISS_COLOUR = "#222222"
COLLISION_COLOUR = "#d62020"

ZOOM_BELOW = 0.35           # inset when the paths span less than this fraction of the field
INSET_SIZE = 0.42           # of the axes


def _xy(rows):
    return [r[1] for r in rows], [r[2] for r in rows]


def _pose_marker(ax, row, colour, length: float, label: str | None, marker: str):
    _, x, y, theta = row[:4]
    t = math.radians(theta)
    ax.annotate("", xy=(x + length * math.sin(t), y + length * math.cos(t)), xytext=(x, y),
                arrowprops=dict(arrowstyle="-|>", color=colour, lw=2.2, mutation_scale=16), zorder=6)
    ax.plot([x], [y], marker=marker, ms=8, color=colour, mec="white", mew=1.2, zorder=7,
            linestyle="none", label=label)


def _draw_scene(ax, field: Field, history: dict, arrow_cm: float, legend: bool) -> None:
    """Everything on one axes; labels only when this axes feeds the legend."""

    def lab(text):
        return text if legend else None

    _draw_floor(ax, field)
    _draw_objects(ax, field, lab)
    _draw_paths(ax, history, arrow_cm, lab)
    _draw_shots(ax, history, lab)


def _draw_floor(ax, field: Field) -> None:
    """Floor, start tile, gridlines, walls and the corner names."""
    W, H, T = field.width_cm, field.height_cm, field.tile_cm
    nx, ny = field.size_tiles
    ax.add_patch(Rectangle((0, 0), W, H, facecolor="#fbfaf5", edgecolor="none", zorder=0))
    corner_xy = [(0, 0), (W, 0), (W, H), (0, H)]
    sx, sy = corner_xy[field.start_corner]
    ax.add_patch(Rectangle((sx if sx == 0 else sx - T, sy if sy == 0 else sy - T), T, T,
                           facecolor="#dff0d8", edgecolor="none", zorder=0.5))
    for k in range(1, nx):
        ax.axvline(k * T, color="#c8c8c8", lw=0.8, zorder=1)
    for k in range(1, ny):
        ax.axhline(k * T, color="#c8c8c8", lw=0.8, zorder=1)
    ax.add_patch(Rectangle((0, 0), W, H, facecolor="none", edgecolor="#333333", lw=4, zorder=5))
    for k, (cx, cy) in enumerate(corner_xy):
        ox, oy = (1 if cx == 0 else -1), (1 if cy == 0 else -1)
        ax.text(cx + ox * 0.27 * T, cy + oy * 0.27 * T, f"C{k}", ha="center", va="center",
                fontsize=10, fontweight="bold", color="#666666", zorder=6, clip_on=True)


def _draw_objects(ax, field: Field, lab) -> None:
    """Obstacles, targets and the launch point."""
    for ob in field.obstacles:
        patch = Polygon(ob.corners_cm(), closed=True) if isinstance(ob, Box) else Circle(ob.center_cm,
                                                                                          ob.radius_cm)
        patch.set(facecolor="#8c8c8c", edgecolor="#444444", lw=1.2, zorder=3)
        ax.add_patch(patch)
    for i, tg in enumerate(field.targets):
        ax.add_patch(Circle(tg.center_cm, tg.radius_cm, facecolor="#ffe3e3", edgecolor=COLLISION_COLOUR,
                            lw=1.8, zorder=2, label=lab("target") if i == 0 else None))
        ax.plot([tg.center_cm[0]], [tg.center_cm[1]], "+", color=COLLISION_COLOUR, ms=10, mew=1.5, zorder=2)
    if field.launch_point_tiles is not None:
        lx, ly = (v * field.tile_cm for v in field.launch_point_tiles)
        ax.plot([lx], [ly], marker="*", color="#7b3fa0", ms=13, ls="none", zorder=3.5, label=lab("launch point"))


def _draw_paths(ax, history: dict, arrow_cm: float, lab) -> None:
    """The true and estimated paths, the start pose and the end poses."""
    true_rows, est_rows = history.get("true") or [], history.get("est") or []
    if est_rows:
        ax.plot(*_xy(est_rows), color=EST_COLOUR, lw=1.8, ls=(0, (5, 3)), zorder=4, label=lab("estimated path"))
    if true_rows:
        ax.plot(*_xy(true_rows), color=TRUE_COLOUR, lw=2.0, zorder=4.5, label=lab("true path"))
        _pose_marker(ax, true_rows[0], START_COLOUR, arrow_cm, lab("start (true)"), "s")
        _pose_marker(ax, true_rows[-1], TRUE_COLOUR, arrow_cm, lab("end (true)"), "o")
    if est_rows:
        _pose_marker(ax, est_rows[-1], EST_COLOUR, arrow_cm, lab("end (estimated)"), "D")


def _draw_shots(ax, history: dict, lab) -> None:
    """Shots (where each ball landed, hit or miss) and collisions."""
    hits = misses = 0
    for shot in history.get("shots") or []:
        (fx, fy), (lx, ly) = shot["from"], shot["landed"]
        ax.plot([fx, lx], [fy, ly], color=SHOT_COLOUR, lw=1.6, ls=":", zorder=5)
        if shot.get("hit"):
            ax.plot([lx], [ly], "*", color=HIT_COLOUR, ms=16, mec="white", zorder=8,
                    label=lab("ball: hit") if hits == 0 else None)
            hits += 1
        else:
            ax.plot([lx], [ly], "o", mfc="none", mec=MISS_COLOUR, ms=9, mew=1.8, zorder=8,
                    label=lab("ball: miss") if misses == 0 else None)
            misses += 1
    cols = history.get("collisions") or []
    if cols:
        ax.plot([c["x"] for c in cols], [c["y"] for c in cols], "x", color=COLLISION_COLOUR, ms=11, mew=2.5,
                zorder=9, linestyle="none", label=lab(f"collision ({len(cols)})"))


def _span(points):
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return min(xs), min(ys), max(xs), max(ys)


def _inset_place(ax, busy, focus) -> list[float]:
    """The corner of the axes ([x0, y0, w, h] in axes fractions) over the fewest busy
    points; among those, the one farthest from the focus (the zoomed paths)."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    scored = []
    for fx, fy in ((0.55, 0.55), (0.03, 0.55), (0.55, 0.03), (0.03, 0.03)):
        bx0, bx1 = x0 + fx * (x1 - x0), x0 + (fx + INSET_SIZE) * (x1 - x0)
        by0, by1 = y0 + fy * (y1 - y0), y0 + (fy + INSET_SIZE) * (y1 - y0)
        count = sum(1 for px, py in busy if bx0 <= px <= bx1 and by0 <= py <= by1)
        away = math.hypot((bx0 + bx1) / 2 - focus[0], (by0 + by1) / 2 - focus[1])
        scored.append((count, -away, [fx, fy, INSET_SIZE, INSET_SIZE]))
    return min(scored)[2]


def _outline(field: Field) -> list[tuple[float, float]]:
    """Corners and centres of the obstacles and targets: what an inset should not hide."""
    points = []
    for ob in field.obstacles:
        x0, y0, x1, y1 = ob.extent_cm()
        points += [(x0, y0), (x1, y0), (x1, y1), (x0, y1), ((x0 + x1) / 2, (y0 + y1) / 2)]
    for tg in field.targets:
        (cx, cy), r = tg.center_cm, tg.radius_cm
        points += [(cx - r, cy - r), (cx + r, cy - r), (cx + r, cy + r), (cx - r, cy + r), (cx, cy)]
    return points


def plot_trajectory(path_png: str, field: Field, history: dict) -> str:
    """Draw the run on the field and save it as a ~900×900 px PNG; returns the path."""
    W, H, T = field.width_cm, field.height_cm, field.tile_cm
    nx, ny = field.size_tiles
    fig, ax = plt.subplots(figsize=(9, 9), dpi=100)
    fig.subplots_adjust(left=0.08, right=0.92, top=0.91, bottom=0.12)
    _draw_scene(ax, field, history, 0.6 * T, legend=True)

    # the field, widened to show an estimate that wandered outside it
    pad = 0.25 * T
    path_points = [(r[1], r[2]) for key in ("true", "est") for r in history.get(key) or []]
    est_points = [(r[1], r[2]) for r in history.get("est") or []]
    xmin, ymin, xmax, ymax = _span(est_points + [(0.0, 0.0), (W, H)])
    ax.set_xlim(max(xmin, -2 * W) - pad, min(xmax, 3 * W) + pad)
    ax.set_ylim(max(ymin, -2 * H) - pad, min(ymax, 3 * H) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    for n, secondary in ((nx, ax.secondary_xaxis("top", functions=(lambda v: v / T, lambda v: v * T))),
                         (ny, ax.secondary_yaxis("right", functions=(lambda v: v / T, lambda v: v * T)))):
        secondary.set_ticks(range(0, n + 1))
        secondary.tick_params(labelsize=8, colors="#666666")
    ax.tick_params(labelsize=9)

    # a small path gets a magnified view
    if path_points:
        px0, py0, px1, py1 = _span(path_points)
        if max(px1 - px0, py1 - py0) < ZOOM_BELOW * min(W, H):
            half = max(px1 - px0, py1 - py0, T) / 2 + 0.3 * T
            cx, cy = (px0 + px1) / 2, (py0 + py1) / 2
            inset = ax.inset_axes(_inset_place(ax, path_points + _outline(field), (cx, cy)))
            _draw_scene(inset, field, history, 0.15 * half, legend=False)
            inset.set_xlim(cx - half, cx + half)
            inset.set_ylim(cy - half, cy + half)
            inset.set_aspect("equal")
            inset.tick_params(labelsize=7)
            inset.set_title(f"zoom ×{min(W, H) / (2 * half):.0f}", fontsize=8, pad=2)
            ax.indicate_inset_zoom(inset, edgecolor="#555555")

    title = history.get("title") or "trajectory"
    ax.set_title(f"{title}\n(top/right axes: tiles of {T:g} cm)", fontsize=12)
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=9, frameon=False,
                   bbox_to_anchor=(0.5, 0.005))
    fig.savefig(path_png)
    plt.close(fig)
    return path_png
