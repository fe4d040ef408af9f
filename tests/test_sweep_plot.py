"""sweep.png reads as well for 10 trials as for 1,000: bins that fit, integer counts, the end
poses on the field with its obstacles (drawn from the records' plain layout data)."""
import random

import pytest

from executive.sweep import summarize, sweep_figure

pytest.importorskip("matplotlib")

W = H = 365.76
FIXED = {"size_cm": [W, H], "tile_cm": 30.48, "start_corner": 0,
         "obstacles": [{"polygon": [[157.6, 66.2], [177.6, 66.2], [177.6, 86.2], [157.6, 86.2]]},
                       {"circle": [76.2, 198.1, 8.0]}],
         "targets": [[289.6, 289.6, 15.0]], "launch_point_cm": None}


def record(seed, rng, layout, fail=False):
    x, y = rng.uniform(20, 340), rng.uniform(20, 340)
    err = rng.uniform(5, 40) if fail else abs(rng.gauss(1.0, 0.5))
    return {"seed": seed, "success": not fail, "reason": "lost" if fail else "mission complete",
            "pose_true": {"x_cm": x, "y_cm": y, "theta_deg": rng.uniform(0, 360)},
            "pos_error_cm": round(err, 4), "head_error_deg": round(abs(rng.gauss(0.5, 0.4)), 4),
            "layout": layout(seed)}


def random_layout(seed):
    r = random.Random(seed)
    return {**FIXED, "obstacles": [{"circle": [r.uniform(60, 300), r.uniform(60, 300), 6.0]}]}


def summary(n, layout=lambda seed: FIXED, fail_every=5):
    rng = random.Random(n)
    recs = [record(i, rng, layout, fail=(i % fail_every == 0)) for i in range(1, n + 1)]
    return summarize("m", recs, 1.0, 1, "istallion sim m.yaml")


def bins(ax) -> int:
    return len({round(p.get_x(), 6) for p in ax.patches})


def integer_ticks(ax) -> bool:
    lo, hi = ax.get_ylim()
    return all(float(t).is_integer() for t in ax.get_yticks() if lo <= t <= hi)


@pytest.mark.parametrize("n", [10, 1000])
def test_histograms_fit_the_data_and_count_in_whole_trials(n):
    fig = sweep_figure(summary(n))
    for ax in fig.axes[:2]:
        k = bins(ax)
        assert (4 <= k <= 8) if n == 10 else (20 <= k <= 50), k
        assert integer_ticks(ax)
        lo, hi = ax.get_xlim()
        assert hi < 60                       # the range of the data, not of a lost outlier alone


def test_end_poses_on_the_fixed_field_with_its_obstacles():
    fig = sweep_figure(summary(10))
    ax = fig.axes[2]
    gids = [p.get_gid() for p in ax.patches]
    assert gids.count("field") == 1 and gids.count("obstacle") == 2 and gids.count("target") == 1
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert -0.1 * W < x0 <= 0 and W <= x1 < 1.1 * W and -0.1 * H < y0 <= 0 and H <= y1 < 1.1 * H


def test_random_layouts_draw_each_failed_trials_obstacles_faintly():
    s = summary(20, layout=random_layout)
    ax = sweep_figure(s).axes[2]
    obstacles = [p for p in ax.patches if p.get_gid() == "obstacle"]
    failed = sum(not r["success"] for r in s["records"])
    assert len(obstacles) == failed == 4
    assert all(p.get_alpha() is not None and p.get_alpha() < 0.5 for p in obstacles)
    assert [p.get_gid() for p in ax.patches].count("field") == 1


def test_records_without_a_layout_or_errors_still_draw():
    s = summary(3)
    for r in s["records"]:
        r.pop("layout")
        r.pop("pos_error_cm")
    s["errors"].pop("pos_error_cm")
    fig = sweep_figure(s)
    assert len(fig.axes) == 3 and not [p for p in fig.axes[2].patches if p.get_gid() == "field"]
    # every trial with the same error: a range around it, not a zero-width one
    s = summary(5)
    for r in s["records"]:
        r["head_error_deg"] = 1.0
    ax = sweep_figure(s).axes[1]
    lo, hi = ax.get_xlim()
    assert lo < 1.0 < hi and bins(ax) >= 1
