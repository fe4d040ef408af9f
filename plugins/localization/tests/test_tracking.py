import pytest

from plugins.localization.tracking import EdgeFinder, HeadingTrack, WallState


def test_heading_track_unwraps_and_interpolates():
    track = HeadingTrack()
    for t, h in [(0.0, 350.0), (0.02, 355.0), (0.04, 2.0), (0.06, 9.0)]:
        track.push(t, h)
    assert track.h == [350.0, 355.0, 362.0, 369.0]
    assert track.turned_deg == pytest.approx(19.0)
    assert track.heading_at(0.03) == pytest.approx(358.5)
    assert track.heading_at(-1.0) == 350.0 and track.heading_at(5.0) == 369.0


def test_heading_track_counter_clockwise_goes_negative():
    track = HeadingTrack()
    for i, h in enumerate([5.0, 0.0, 355.0, 350.0]):
        track.push(i * 0.02, h)
    assert track.latest == pytest.approx(-10.0)
    with pytest.raises(ValueError):
        track.push(0.0, 340.0)   # time must increase


def test_wall_state_hysteresis():
    w = WallState(45.0, 3.0)
    assert w.push(None) is None
    assert w.push(60.0) is False
    assert w.push(44.0) is True
    assert w.push(47.0) is True        # between threshold and release: still a wall
    assert w.push(48.5) is False
    with pytest.raises(ValueError):
        WallState(0.0)


def run(finder, samples):
    for h, s in samples:
        hit = finder.push(h, s)
        if hit is not None:
            return hit
    return None


def test_edge_needs_the_opposite_state_over_arm_deg_first():
    f = EdgeFinder(want=True, arm_deg=30.0)
    # wall at once (start facing it), a short open run, then a long one, then the wall
    samples = [(0, True), (2, False), (10, False), (12, True), (14, False), (50, False), (52, True)]
    assert run(f, samples) == 52


def test_edge_confirmation_ignores_short_blips_and_reports_the_run_start():
    f = EdgeFinder(want=False, arm_deg=20.0, confirm_deg=10.0)
    samples = [(0, True), (10, True), (12, False), (14, True), (30, True),   # a 2-degree no-echo blip
               (32, False), (36, False), (43, False)]
    assert run(f, samples) == 32


def test_a_blip_does_not_break_the_opposite_run():
    f = EdgeFinder(want=False, arm_deg=20.0, confirm_deg=10.0)
    # wall 0..8, blip at 9, wall 10..25: the wall run 0..25 counts in one piece
    samples = [(0, True), (8, True), (9, False), (10, True), (25, True), (26, False), (37, False)]
    assert run(f, samples) == 26


def test_edge_counter_clockwise_headings_decrease():
    f = EdgeFinder(want=True, arm_deg=30.0)
    samples = [(100, True), (95, False), (60, False), (58, True)]
    assert run(f, samples) == 58
