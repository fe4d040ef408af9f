"""The crossbow's shot sequence on a model motor, and fire against the simulator."""

import pytest

from executive import BallLauncher, wrap180
from plugins.launcher.ball_launcher import Crossbow, CrossbowMagazine, MagazineEmpty

T = 30.48

DT = 0.04


class Motors:
    """Two model motors: the speed follows the command within an acceleration limit, the
    tachometer counts whole degrees (independent of the code under test)."""

    def __init__(self, accel_dps2=20000.0, stuck=(), stuck_until_s=float("inf")):
        self.angle = {"m1": 0.0, "m2": 0.0}
        self.speed = {"m1": 0.0, "m2": 0.0}
        self.accel, self.stuck, self.stuck_until_s = accel_dps2, stuck, stuck_until_s
        self.trace = []
        self.t = 0.0

    def tacho(self):
        return {m: int(a // 1) for m, a in self.angle.items()}

    def apply(self, speeds, dt=DT, substeps=8):
        h = dt / substeps
        for _ in range(substeps):
            for m, cmd in speeds.items():
                v = self.speed[m]
                dv = max(-self.accel * h, min(self.accel * h, cmd - v))
                self.speed[m] = 0.0 if m in self.stuck and self.t < self.stuck_until_s else v + dv
                self.angle[m] += self.speed[m] * h
            self.t += h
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
    bow, motors = Crossbow(step_timeout_s=1.0, jam_retries=0), Motors(stuck=("m1",))
    done, error, now = run_shot(bow, motors)
    assert not done
    assert error == "launcher motor m1 jammed (turned 0° of 135° in 1 s, step 3 of 5)"
    # m2 cocked and unwound (about 1.3 s), then m1 had 1 s
    assert now == pytest.approx(2.3, abs=0.3)


def test_a_jam_that_clears_is_backed_off_and_retried_and_the_shot_completes():
    # m2 cannot turn for the first 3.2 s: the cock step times out at 3 s, m2 backs off, tries again
    bow, motors = Crossbow(), Motors(stuck=("m2",), stuck_until_s=3.2)
    jams = []
    bow.on_jam = jams.append
    shot = bow.shot(motors.tacho(), 0.0)
    now, notes = 0.0, set()
    while not shot.done:
        speeds, done, error = shot.step(motors.tacho(), now)
        assert not error and now < 20.0
        notes.add(shot.note)
        motors.apply(speeds)
        now += DT
    assert [(j["motor"], j["step"], j["retry"], j["retries"], j["gave_up"]) for j in jams] == [("m2", 1, 1, 2, False)]
    assert "launcher motor m2 jammed (turned 0° of 380° in 3 s, step 1 of 5): backing off 15°, retry 1 of 2" in notes
    assert shot.note == ""                        # cleared once the step was done
    # m2 turned back about 15° (the back-off) before it cocked, then the shot went on to the end
    first = next(k for k, a in enumerate(motors.trace) if a["m2"] >= 360.0)
    assert -18.0 < min(a["m2"] for a in motors.trace[:first]) < -10.0
    assert abs(motors.angle["m1"]) < 5.0 and abs(motors.angle["m2"]) < 5.0


def test_a_jam_that_never_clears_fails_after_the_retries_with_the_reason():
    bow, motors = Crossbow(step_timeout_s=1.0, jam_retries=2, jam_backoff_s=0.5), Motors(stuck=("m1",))
    jams = []
    bow.on_jam = jams.append
    done, error, now = run_shot(bow, motors)
    assert not done
    assert error == ("launcher motor m1 jammed (turned 0° of 135° in 1 s, step 3 of 5): still jammed after "
                     "2 retries, each after backing off 15°"), error
    assert [(j["retry"], j["gave_up"]) for j in jams] == [(1, False), (2, False), (2, True)]
    # m2's 1.3 s, then three tries of 1 s with two back-offs of 0.5 s between them
    assert now == pytest.approx(1.3 + 3 * 1.0 + 2 * 0.5, abs=0.3)


def test_the_jam_settings_are_declared_with_units_and_bounds():
    by_name = {s.name: s for s in Crossbow.SETTINGS}
    assert by_name["jam_retries"].default == 2 and by_name["jam_retries"].min == 0
    assert by_name["jam_backoff_deg"].unit == "deg" and by_name["jam_backoff_s"].unit == "s"
    assert all(by_name[n].description for n in ("jam_retries", "jam_backoff_deg", "jam_backoff_s"))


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


def test_a_field_beyond_the_largest_is_refused_saying_the_limit(run_behaviour, range_field):
    r = run_behaviour('choose_launch_point: {target: [2, 2], field_tiles: [65, 4]}', blackboard={"launch_point": None},
                      field=range_field, max_ticks=10)
    assert r.status == "FAILURE" and "field_tiles[0] must be within 1..64 tiles, got 65" in r.reason, r.reason


# --- a jammed launcher in the simulator (--faults) -----------------------------------------------

def _fire_with_a_jam(tmp_path, robot_config, registry, field, duration_s):
    """fire one ball at the range target while the launcher jams from 0.5 s into the node for
    duration_s: the run's result, its trace events, the node's feedback messages and the robot."""
    import json

    from executive.faults import load_faults
    from executive.mission import load_mission
    from executive.runtime import Runner

    mission, faults = tmp_path / "jam.yaml", tmp_path / "jam_faults.yaml"
    mission.write_text("root:\n  fire: {name: fire, count: 1}\n")
    faults.write_text("faults:\n  - {kind: launcher_jam, start: {node: fire, after_s: 0.5}, "
                      f"duration_s: {duration_s}}}\n")
    trace = tmp_path / "jam.trace.jsonl"
    runner = Runner(load_mission(str(mission), registry), robot_config, trace_path=str(trace),
                    overrides={"driver": {"seed": 1, "field": field}}, seed=1,
                    faults=load_faults(str(faults)), max_time_s=60.0)
    result = runner.run()
    lines = [json.loads(line) for line in trace.read_text().splitlines() if line.strip()]
    feedback = [t["feedback"]["fire"] for t in lines if "fire" in t.get("feedback", {})]
    return result, [e for e in lines if e.get("type") == "event"], feedback, runner.robot


def test_fire_retries_a_shot_through_a_jam_that_clears_and_hits(tmp_path, robot_config, istallion_registry,
                                                                   range_field, clean_blackboard):
    # jammed 0.5-3.5 s: the cock step times out at 3 s, backs off, and the retry at 3.5 s goes through
    result, events, feedback, _ = _fire_with_a_jam(tmp_path, robot_config, istallion_registry, range_field, 3.0)
    assert result.status == "SUCCESS", result.reason
    assert result.stats["shots"] == 1 and result.stats["hits"] == 1
    jams = [e for e in events if e.get("kind") == "launcher_jam"]
    assert [(j["motor"], j["step"], j["retry"], j["gave_up"]) for j in jams] == [("m2", 1, 1, False)]
    assert ("ball 1 of 1: launcher motor m2 jammed (turned 312° of 380° in 3 s, step 1 of 5): backing off 15°, "
            "retry 1 of 2") in feedback        # what the tree shows while it retries


def test_fire_fails_on_a_jam_that_never_clears_naming_the_shot_and_stops_the_motors(
        tmp_path, robot_config, istallion_registry, range_field, clean_blackboard):
    result, events, _, robot = _fire_with_a_jam(tmp_path, robot_config, istallion_registry, range_field, 100.0)
    assert result.status == "FAILURE"
    # the last try's turn: none (m2 had turned 312° of the first before the jam struck)
    assert ("'fire' failed: ball 1 of 1: launcher motor m2 jammed (turned 0° of 380° in 3 s, step 1 of 5): "
            "still jammed after 2 retries, each after backing off 15°") in result.reason, result.reason
    assert result.stats["shots"] == 0
    jams = [e for e in events if e.get("kind") == "launcher_jam"]
    assert [(j["retry"], j["gave_up"]) for j in jams] == [(1, False), (2, False), (2, True)]
    assert robot.commands["m1"] == 0.0 and robot.commands["m2"] == 0.0
