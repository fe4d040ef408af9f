"""The crossbow's shot sequence on a model motor, and fire against the simulator."""

import pytest

from executive import BallLauncher, wrap180
from plugins.launcher.ball_launcher import Crossbow, CrossbowMagazine, MagazineEmpty

T = 30.48

DT = 0.04


class Motors:
    """Two model motors: the speed follows the command within an acceleration limit, the
    tachometer counts whole degrees (independent of the code under test)."""

    def __init__(self, accel_dps2=20000.0, stuck=()):
        self.angle = {"m1": 0.0, "m2": 0.0}
        self.speed = {"m1": 0.0, "m2": 0.0}
        self.accel, self.stuck = accel_dps2, stuck
        self.trace = []

    def tacho(self):
        return {m: int(a // 1) for m, a in self.angle.items()}

    def apply(self, speeds, dt=DT, substeps=8):
        h = dt / substeps
        for _ in range(substeps):
            for m, cmd in speeds.items():
                v = self.speed[m]
                dv = max(-self.accel * h, min(self.accel * h, cmd - v))
                self.speed[m] = 0.0 if m in self.stuck else v + dv
                self.angle[m] += self.speed[m] * h
            self.trace.append(dict(self.angle))


def run_shot(bow, motors, t0=0.0, max_s=20.0):
    shot = bow.shot(motors.tacho(), t0)
    now = t0
    while now < t0 + max_s:
        speeds, done, error = shot.step(motors.tacho(), now)
        motors.apply(speeds)
        now += DT
        if done or error:
            motors.apply({"m1": 0.0, "m2": 0.0}, dt=0.2)   # let the motors come to rest
            return done, error, now
    raise AssertionError("the shot never ended")


def test_a_shot_passes_the_simulated_mechanism_thresholds_in_order():
    # the default settings against the simulator's defaults (SimModel): cock at m2 >= 360,
    # string free at m2 <= 90, load at m1 <= -120, trigger at m1 >= +90 (angles from rest)
    bow, motors = Crossbow(), Motors()
    done, error, _ = run_shot(bow, motors)
    assert done and not error
    events, cocked, free, loaded = [], False, False, False
    for a in motors.trace:
        if not cocked and a["m2"] >= 360.0:
            cocked = True
            events.append("cocked")
        if cocked and not free and a["m2"] <= 90.0:
            free = True
            events.append("free")
        if not loaded and a["m1"] <= -120.0:
            loaded = True
            events.append(("loaded", free))
        if loaded and a["m1"] >= 90.0:
            events.append(("fired", free))
            break
    assert events == ["cocked", "free", ("loaded", True), ("fired", True)]
    # and both motors are back at rest (within a few degrees of overshoot)
    assert abs(motors.angle["m1"]) < 5.0 and abs(motors.angle["m2"]) < 5.0


def test_overshoot_is_not_carried_from_shot_to_shot():
    bow, motors = Crossbow(approach_deg=0.1, min_dps=600.0), Motors(accel_dps2=8000.0)  # overshoots
    t = 0.0
    rests = []
    for _ in range(5):
        done, error, t = run_shot(bow, motors, t)
        assert done and not error
        rests.append(dict(motors.angle))
    # each step may overshoot by a tick at speed plus the braking: 600 * 0.04 + 600² / (2 * 8000)
    # = 46.5°. Goals are angles from the first shot's rest, so where the motors come to rest
    # stays within one overshoot; steps measured from where the motor stands would add them up
    overshoot = 600.0 * DT + 600.0 ** 2 / (2 * 8000.0)
    for m in ("m1", "m2"):
        assert all(abs(r[m]) < overshoot for r in rests)
        assert all(r[m] < 0.0 for r in rests)   # the last step of each motor turns it backwards


def test_a_stuck_motor_fails_the_shot_with_the_reason():
    bow, motors = Crossbow(step_timeout_s=1.0), Motors(stuck=("m1",))
    done, error, now = run_shot(bow, motors)
    assert not done
    assert "launcher motor m1 turned 0° of 135°" in error and "step 3 of 5" in error
    # m2 cocked and unwound (about 1.3 s), then m1 had 1 s
    assert now == pytest.approx(2.3, abs=0.3)


def test_magazine_counts_down_and_raises_when_empty():
    mag = CrossbowMagazine(2)
    assert mag.count == 2 and not mag.empty
    assert mag.take() == 1
    assert mag.take() == 0
    assert mag.empty
    with pytest.raises(MagazineEmpty):
        mag.take()
    assert mag.count == 0  # a failed take changes nothing


@pytest.mark.parametrize("bad", [-1, 1.5])
def test_magazine_rejects_bad_counts(bad):
    with pytest.raises(ValueError):
        CrossbowMagazine(bad)


def test_empty_magazine():
    with pytest.raises(MagazineEmpty):
        CrossbowMagazine(0).take()


def test_the_crossbow_is_a_ball_launcher():
    bow = Crossbow(range_cm=120.0, balls=2)
    assert isinstance(bow, BallLauncher) and bow.range_cm == 120.0 and bow.magazine.count == 2
    bow.load_magazine(4)
    assert bow.magazine.count == 4
    salvo = bow.salvo(-1, balls=3)    # -1: every ball; balls reloads the magazine
    assert salvo.count == 3 and bow.magazine.count == 3 and not salvo.done


def test_magazine_comes_from_the_settings_and_the_blackboard(run_behaviour, range_field):
    r = run_behaviour("fire: {count: 2}", field=range_field, max_ticks=1000)
    assert r.status == "SUCCESS", r.reason
    assert r.stats["shots"] == 2
    assert r.blackboard["balls"] == 3                      # the crossbow's 5, less two
    assert r.robot.module("ball_launcher").magazine.count == 3
    fired = [e for e in r.events if e.get("kind") == "fired"]
    assert [e["balls_left"] for e in fired] == [4, 3]


def test_fire_all_hits_a_target_at_the_range(run_behaviour, range_field):
    # the world's magazine count (3) lands on the blackboard's 'balls'
    r = run_behaviour("fire: {count: -1}", blackboard={"balls": 0}, field=range_field, balls=3,
                      max_ticks=2000)
    assert r.status == "SUCCESS", r.reason
    assert r.stats["shots"] == 3 and r.stats["hits"] == 3
    assert r.blackboard["balls"] == 0
    shots = [e for e in r.events if e.get("kind") == "shot"]
    assert [s["balls_left"] for s in shots] == [2, 1, 0]   # the simulator's own magazine


def test_fire_more_than_the_magazine_fires_what_is_there_and_fails(run_behaviour, range_field):
    r = run_behaviour("fire: {count: 3}", blackboard={"balls": 0}, field=range_field, balls=1,
                      max_ticks=2000)
    assert r.status == "FAILURE"
    assert "the magazine is empty after 1 of 3 balls" in r.reason
    assert r.stats["shots"] == 1 and r.blackboard["balls"] == 0
    assert r.robot.commands["m1"] == 0.0 and r.robot.commands["m2"] == 0.0


def test_fire_at_a_target_aims_first(run_behaviour, range_field):
    # a target 150 cm away at 30° east of north: turn, then fire
    r = run_behaviour("fire: {count: 1, target: [8.4606, 8.2622]}", field=range_field, max_ticks=2000)
    assert r.status == "SUCCESS", r.reason
    assert abs(wrap180(r.pose_true.theta_deg - 30.0)) < 1.0
    shot = next(e for e in r.events if e.get("kind") == "shot")
    assert abs(wrap180(shot["heading"] - 30.0)) < 1.0


def test_firing_from_beyond_the_range_is_refused_with_the_reason(run_behaviour, range_field):
    # a target 240 cm north of the robot; the crossbow's range is 150 cm
    r = run_behaviour("fire: {count: 1, target: [6, 11.87]}", field=range_field, max_ticks=2000)
    assert r.status == "FAILURE" and r.stats["shots"] == 0
    assert ("'fire' failed: the target is 240 cm away, beyond the launcher's range of 150 cm (+5 cm): not "
            "firing (allow_out_of_range: true fires anyway)") in r.reason, r.reason
    assert r.robot.commands["m1"] == 0.0 and r.robot.commands["m2"] == 0.0


def test_firing_from_beyond_the_range_when_the_mission_allows_it_warns(run_behaviour, range_field, capfd):
    r = run_behaviour("fire: {count: 1, target: [6, 11.87], allow_out_of_range: true}", field=range_field,
                      max_ticks=2000)
    assert r.status == "SUCCESS" and r.stats["shots"] == 1
    warning = next(e for e in r.events if e.get("kind") == "warning")
    assert warning["node"] == "fire" and warning["range_cm"] == 150.0
    assert abs(warning["distance_cm"] - 240.0) < 3.0
    err = capfd.readouterr().err
    assert "istallion: warning: 'fire' fires at a target 240 cm away, beyond the launcher's range of 150 cm" in err


def test_firing_within_range_does_not_warn(run_behaviour, range_field, capfd):
    r = run_behaviour("fire: {count: 1, target: [6, 8.9213]}", field=range_field, max_ticks=2000)
    assert r.status == "SUCCESS"
    assert not [e for e in r.events if e.get("kind") == "warning"]
    assert "warning" not in capfd.readouterr().err


def test_fire_writes_the_balls_left_to_the_key_the_mission_gives(run_behaviour, range_field):
    r = run_behaviour("fire: {count: 1, balls: ammo}", blackboard={"ammo": 2}, field=range_field,
                      max_ticks=1000)
    assert r.status == "SUCCESS", r.reason
    assert r.blackboard["ammo"] == 1
    assert [e["balls_left"] for e in r.events if e.get("kind") == "fired"] == [1]


@pytest.mark.parametrize("value, needle", [("nope", "invalid literal"), (-2, "whole number >= 0")])
def test_fire_refuses_a_blackboard_balls_that_is_no_ball_count(run_behaviour, range_field, value, needle):
    node = ("sequence: {children: [{set: {key: ammo, value: %s}}, {fire: {count: 1, balls: ammo}}]}"
            % (f'"{value}"' if isinstance(value, str) else value))
    r = run_behaviour(node, field=range_field, max_ticks=100)
    assert r.status == "FAILURE"
    assert "blackboard 'balls' is not a ball count" in r.reason and needle in r.reason
    assert r.stats["shots"] == 0


# --- the launch point ---------------------------------------------------------------------------

def test_a_launch_point_is_derived_when_none_is_given(run_behaviour, range_field):
    # no launch point on the blackboard: a gridline crossing about 150 cm from the target [9.5, 9.5]
    r = run_behaviour('choose_launch_point: {target: [9.5, 9.5]}', blackboard={"launch_point": None},
                      field=range_field, max_ticks=10)
    assert r.status == "SUCCESS", r.reason
    x, y = r.blackboard["launch_point"]
    assert x == int(x) and y == int(y) and 1 <= x <= 11 and 1 <= y <= 11
    assert [x, y] == [6.0, 6.0]             # 150.9 cm from the target: the best crossing
    event = next(e for e in r.events if e.get("kind") == "launch_point")
    assert event["derived"] and event["point"] == [x, y] and abs(event["distance_cm"] - 150.0) < 1.0


def test_a_given_launch_point_is_kept(run_behaviour, range_field):
    r = run_behaviour('choose_launch_point: {target: [9.5, 9.5]}', blackboard={"launch_point": [9.5, 4.58]},
                      field=range_field, max_ticks=10)
    assert r.status == "SUCCESS" and r.blackboard["launch_point"] == [9.5, 4.58]
    assert not next(e for e in r.events if e.get("kind") == "launch_point")["derived"]


def test_the_derived_launch_point_keeps_out_of_the_no_go_zones(run_behaviour, range_field):
    zone = {"circle": {"center": [6 * T, 6 * T], "radius_cm": 20}}    # over the best crossing
    r = run_behaviour('choose_launch_point: {target: [9.5, 9.5]}',
                      blackboard={"launch_point": None, "no_go": [zone]}, field=range_field, max_ticks=10)
    assert r.status == "SUCCESS", r.reason
    # the next best crossings are 144.6 cm away; of those, the nearest the robot (at [6, 4])
    assert r.blackboard["launch_point"] == [8.0, 5.0]


def test_no_crossing_within_range_is_refused_with_the_reason(run_behaviour, range_field):
    # a 4 x 4 field: no crossing is 150 cm from anything on it
    r = run_behaviour('choose_launch_point: {target: [2, 2], field_tiles: [4, 4]}', blackboard={"launch_point": None},
                      field=range_field, max_ticks=10)
    assert r.status == "FAILURE"
    assert ("no free gridline crossing of the 4 x 4 tile field is within 10 cm of the launcher's range "
            "(150 cm) of the target [2.00, 2.00] tiles") in r.reason, r.reason
