"""Random competition layouts: every rule a competition would keep."""
import math

import numpy as np
import pytest

from plugins.sim.field import load_field
from plugins.sim.layout import _seg_dist, random_layout

import os

BASE = load_field(os.path.join(os.path.dirname(__file__), "..", "..", "..", "missions", "fields", "empty.yaml"))
RANGE = 150.0


@pytest.mark.parametrize("seed", range(60))
def test_layout_rules(seed):
    f = random_layout(BASE, np.random.default_rng(seed), RANGE, obstacles=3)
    T = f.tile_cm
    (tx, ty), = [t.center_tiles for t in f.targets]
    lx, ly = f.launch_point_tiles
    # the launch point is at the crossbow's range from the target, inside the field
    assert math.hypot(tx - lx, ty - ly) * T == pytest.approx(RANGE, abs=0.2)
    assert 1 <= lx <= 11 and 1 <= ly <= 11
    local = [(1, 1), (11, 1), (11, 11), (1, 11)][f.start_corner]
    for ob in f.obstacles:
        p = ob.center_tiles
        assert math.hypot(p[0] - local[0], p[1] - local[1]) >= 2.2      # localization area free
        assert _seg_dist(p, (lx, ly), (tx, ty)) >= 1.0                 # line of fire free
        assert math.hypot(p[0] - lx, p[1] - ly) >= 1.5
    assert len(f.obstacles) <= 3


def test_layouts_differ_and_repeat():
    a = random_layout(BASE, np.random.default_rng(1), RANGE)
    b = random_layout(BASE, np.random.default_rng(1), RANGE)
    c = random_layout(BASE, np.random.default_rng(2), RANGE)
    assert a == b and a != c
    corners = {random_layout(BASE, np.random.default_rng(s), RANGE).start_corner for s in range(40)}
    assert corners == {0, 1, 2, 3}
