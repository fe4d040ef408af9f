"""The live view draws the field and the robot (headless, SDL's dummy driver)."""
import os

import pytest

pygame = pytest.importorskip("pygame", reason="the view is optional: pip install 'istallion[view]'")

from executive import Pose  # noqa: E402
from plugins.sim.field import load_field  # noqa: E402
from plugins.sim.view import LiveView  # noqa: E402

HERE = os.path.dirname(__file__)
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))


def test_view_draws_robot_where_it_is(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    field = load_field(os.path.join(ROOT, "missions", "fields", "open.yaml"))
    view = LiveView(field, every=1)
    try:
        truth = Pose(100.0, 200.0, 90.0)
        view.update(1.0, truth, None)
        # the robot's heading line (blue) is drawn 6 cm east of its centre
        assert view.screen.get_at(view.px(106.0, 200.0))[:3] == (30, 90, 200)
        # and an empty floor spot stays floor-coloured
        assert view.screen.get_at(view.px(50.0, 50.0))[:3] == (250, 250, 245)
    finally:
        view.close()
