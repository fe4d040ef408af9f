"""A ground station watching a fast (free-running) simulation: the telemetry is stamped
in simulated time, every sample reaches it, and what it sees at the end is the run's
real end state (the summary's final pose and status)."""
import io

import pytest

from plugins.mavlink.gcs_cli import watch

from .runrig import SimRun


def recording(gcs) -> list:
    """The time_boot_ms of every LOCAL_POSITION_NED the ground station reads (once each:
    poll() hands a message back again that until() left unread)."""
    stamps, seen = [], {}          # id -> the message, kept alive so no id is reused
    poll = gcs.poll

    def recording_poll():
        msgs = poll()
        for m in msgs:
            if m.get_type() == "LOCAL_POSITION_NED" and id(m) not in seen:
                seen[id(m)] = m
                stamps.append(m.time_boot_ms)
        return msgs

    gcs.poll = recording_poll
    return stamps


def test_watching_a_fast_simulation_shows_its_real_end(tmp_path):
    mission = tmp_path / "short.yaml"
    mission.write_text("root:\n  sequence:\n    children:\n      - drive: {distance_cm: 60}\n"
                       "      - rotate: {angle_deg: 45}\n")
    run = SimRun(tmp_path, mission=str(mission))
    gcs = run.gcs()
    out = io.StringIO()
    try:
        gcs.connect()
        stamps = recording(gcs)
        gcs.start()
        code = watch(gcs, out)
    finally:
        gcs.close()
    result = run.wait()
    assert result.status == "SUCCESS" and code == 0, out.getvalue()
    assert result.wall_time_s < result.sim_time_s              # it did run fast
    tel = gcs.telemetry()
    est = result.pose_est
    assert tel["state"] == "done"
    assert (tel["pose"]["x_cm"], tel["pose"]["y_cm"]) == pytest.approx((est["x_cm"], est["y_cm"]), abs=0.01)
    assert tel["pose"]["theta_deg"] == pytest.approx(est["theta_deg"], abs=0.01)
    assert tel["time_s"] == pytest.approx(result.sim_time_s, abs=0.001)
    # every 5 Hz sample of simulated time, in order, the last one at the end
    started = run.events("link_start")[0]["t"]
    assert stamps == sorted(stamps) and stamps[-1] == round(result.sim_time_s * 1000)
    assert len([s for s in stamps if s >= started * 1000]) >= 5 * (result.sim_time_s - started) - 1
    # the watch's last status line is the end: the run's time, its final pose
    last = [line for line in out.getvalue().splitlines() if line.startswith("[")][-1]
    assert last.startswith(f"[{result.sim_time_s:6.1f} s] done")
    assert f"x {est['x_cm']:6.1f} y {est['y_cm']:6.1f} cm" in last
    assert out.getvalue().splitlines()[-1] == "mission done"
