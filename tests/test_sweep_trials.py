"""Sweeps run what was asked: a given field's layout, the user's --set over the sweep's
settings, a reproduce command that reproduces, and an exit code CI can rely on."""
import json
import os
import shlex

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
COMPETITION = os.path.join(ROOT, "missions", "competition.yaml")
MINIMAL = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
FIELDS = os.path.join(ROOT, "missions", "fields")


def sweep(tmp_path, mission, *extra, n=3, code=None, name="sw"):
    out = tmp_path / name
    rc = main(["sweep", mission, "-n", str(n), "--jobs", "1", "--out", str(out), "-q", *extra])
    if code is not None:
        assert rc == code
    return json.loads((out / "sweep.json").read_text()), rc


def layouts(s):
    return [json.dumps([r["world"], r.get("layout")], sort_keys=True) for r in s["records"]]


# --- item 1: --field F runs every trial on F's layout ------------------------------------

def test_a_given_field_is_every_trials_layout(tmp_path):
    field = os.path.join(FIELDS, "clear.yaml")   # start corner 0, a box and a cylinder, random start
    s, _ = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--field", field, "--min-success", "0")
    assert len(set(layouts(s))) == 1
    world = s["records"][0]["world"]
    assert world == {"start_corner": 0, "obstacles": 2, "target": [9.5, 9.5], "launch_point": None}
    # what the field leaves random still varies: the start pose in the corner tile, the noise
    assert len({json.dumps(r["pose_true"]) for r in s["records"]}) == 3
    assert "randomize" not in s["command"] and f"--field {field}" in s["command"]


def test_a_fixed_start_field_gives_successful_trials(tmp_path):
    # open.yaml fixes the start pose: the odometer starts there, so a mission that never
    # localizes knows where it is and every trial ends within the truth check
    s, rc = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--field", os.path.join(FIELDS, "open.yaml"))
    assert rc == 0 and s["successes"] == 3
    assert all(r["pos_error_cm"] < 5 for r in s["records"])


def test_randomize_asks_for_random_layouts_on_the_fields_size(tmp_path):
    s, _ = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--field", os.path.join(FIELDS, "open.yaml"),
                 "--randomize", "--min-success", "0", n=2)
    assert len(set(layouts(s))) == 2
    assert "--set driver.randomize=true" in s["command"]
    # without --field a sweep randomizes; --no-randomize keeps the robot config's field
    s, _ = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--min-success", "0", n=2)
    assert len(set(layouts(s))) == 2
    s, _ = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--no-randomize", "--min-success", "0", n=2)
    assert len(set(layouts(s))) == 1 and s["records"][0]["world"]["start_corner"] == 0


# --- item 2: the user's --set wins over the sweep's own settings ---------------------------

def test_the_users_set_wins_over_the_sweep_settings(tmp_path):
    s, _ = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--set", "driver.randomize=false", "--min-success", "0")
    assert len(set(layouts(s))) == 1            # the config's field, not random layouts
    assert "randomize=true" not in s["command"] and "--set driver.randomize=false" in s["command"]


# --- item 3: the recorded command reproduces the trial -------------------------------------

def reproduce(tmp_path, s, record) -> dict:
    """Run a trial's recorded command as a shell would split it; its summary."""
    failures = {f["seed"]: f["reproduce"] for f in s["failures"]}
    command = failures.get(record["seed"], f"{s['command']} --seed {record['seed']}")
    argv = shlex.split(command)
    assert argv[:2] == ["istallion", "sim"]
    out = tmp_path / f"again_{record['seed']}"
    main(argv[1:] + ["--out", str(out)])
    return json.loads((out / "summary.json").read_text())


def same_run(summary: dict, record: dict) -> None:
    """A trial's record and the sim summary of its reproduce command tell the same run."""
    assert summary["status"] == record["status"]
    assert summary["success"] == record["tree_success"]
    assert summary["reason"] == record["tree_reason"]
    for key in ("sim_time_s", "pose_true", "pose_est", "shots", "hits", "collisions"):
        assert summary[key] == record[key], key
    if "error" in summary:  # the poses being equal, so are the errors
        assert summary["error"] == {"position_cm": record["pos_error_cm"], "heading_deg": record["head_error_deg"]}
    assert summary["seed"] == record["seed"]


def test_the_reproduce_command_reproduces_trials_failed_ones_included(tmp_path):
    # a list value that needs quoting, a --set over the sweep's own settings, random layouts:
    # the square mission, never localizing, fails the truth check on random layouts
    s, rc = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--set", "odometer.start_pose=[0, 0, 0]",
                  "--set", "driver.slip_sigma=0.03", n=2)
    assert rc == 1 and s["successes"] == 0 and len(s["failures"]) == 2
    for record in s["records"]:
        same_run(reproduce(tmp_path, s, record), record)


def test_reproducing_tree_failures_and_successes_on_a_field(tmp_path):
    # a fixed field with a tight truth check: successes and truth failures in one sweep
    s, _ = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--field", os.path.join(FIELDS, "open.yaml"),
                 "--set", "driver.slip_sigma=0.005", "--max-error-cm", "1.5", "--min-success", "0", n=3)
    assert 0 < s["successes"] < 3
    for record in s["records"]:
        same_run(reproduce(tmp_path, s, record), record)
    # a harsh setting fails the tree itself (the localization sees no wall)
    s, _ = sweep(tmp_path, COMPETITION, "--set", "driver.us_valid_fraction=0.05", "--min-success", "0", n=1,
                 name="harsh")
    assert s["successes"] == 0 and not any(r["tree_success"] for r in s["records"])
    for record in s["records"]:
        same_run(reproduce(tmp_path, s, record), record)


# --- item 4: --min-success -------------------------------------------------------------------

def test_sweep_exits_1_below_min_success(tmp_path, capsys):
    # square on random layouts: every trial is lost (0 %), below the default 95 %
    s, rc = sweep(tmp_path, SQUARE, "--robot", MINIMAL, n=1)
    assert rc == 1 and s["success_rate"] == 0.0 and s["min_success"] == 0.95
    err = capsys.readouterr().err
    assert "success rate 0.0 % is below --min-success 95 %" in err
    s, rc = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--min-success", "0", n=1)
    assert rc == 0
    s, rc = sweep(tmp_path, SQUARE, "--robot", MINIMAL, "--field", os.path.join(FIELDS, "open.yaml"),
                  "--min-success", "1", n=1)
    assert rc == 0 and s["success_rate"] == 1.0


@pytest.mark.parametrize("value", ["1.5", "-0.1", "95", "nan"])
def test_a_bad_min_success_is_one_line(tmp_path, capsys, value):
    rc = main(["sweep", SQUARE, "-n", "1", "--robot", MINIMAL, "--out", str(tmp_path), "-q",
               "--min-success", value])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--min-success" in err[0] and "between 0 and 1" in err[0]


@pytest.mark.parametrize("args, words", [
    (["-n", "99999999999999999999"], "-n must be at most"),          # used to build 10^20 specs: 20 GB, deaf to SIGTERM
    (["-n", "2", "--seed", "-5"], "--seed"),                          # used to run: every trial a ValueError, exit 1
    (["-n", "3", "--seed", str(2 ** 63 - 2)], "--seed"),              # used to run 2 trials, then exit 3
])
def test_trial_count_and_seeds_are_checked_before_any_trial(tmp_path, capsys, args, words):
    rc = main(["sweep", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "out"), "-q", *args])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert not (tmp_path / "out").exists()


def test_min_success_is_in_the_help(capsys):
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "--min-success" in out and "exit 1" in out and "0.95" in out
    assert "--randomize" in out


def test_a_hardware_config_is_refused_without_the_sim_only_hint(tmp_path, capsys):
    ev3 = os.path.join(ROOT, "missions", "robots", "ev3.yaml")
    assert main(["sweep", SQUARE, "--robot", ev3, "-n", "1", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    # it used to say "add --fake-sysfs", an option sweep does not have
    assert err.endswith("'istallion sweep' needs a simulated driver; this config uses 'ev3' "
                        "(a sweep runs on the simulator only: e.g. --robot missions/robots/sim.yaml)"), err
    assert "--fake-sysfs" not in err and not (tmp_path / "out").exists()


def test_the_progress_bar_is_drawn_on_a_terminal_only(tmp_path, capfd):
    # a pipe or a log file used to get tqdm's bar, redrawn line after line
    assert main(["sweep", SQUARE, "--robot", MINIMAL, "-n", "2", "--out", str(tmp_path / "out")]) in (0, 1)
    err = capfd.readouterr().err
    assert "trial/s" not in err and "%|" not in err, err
