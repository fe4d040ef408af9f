"""The `sim` driver: the control loop's robot, played by a pymunk World.

The driver owns the simulated clock (a SimulatedDriver): the loop calls
`advance(dt)` once per control cycle. Its settings are the field file, the
seed and every SimModel setting (see world.py for the model).
"""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path
from typing import ClassVar

from executive import MOTORS, DriverError, Geometry, Pose, SensorFrame, Setting, SimulatedDriver, validate_values

from .field import Cylinder, Field, load_field
from .model import SimModel

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_FIELD = "missions/fields/default.yaml"


def _model_settings() -> tuple[Setting, ...]:
    """One setting per SimModel field, with its default, unit and description."""
    settings = []
    for f in dataclasses.fields(SimModel):
        meta = f.metadata
        settings.append(Setting(f.name, f.type, f.default, meta.get("unit", ""), meta.get("description", ""),
                                min=meta.get("min"), max=meta.get("max")))
    return tuple(settings)


def resolve_field_path(path: str) -> str:
    """A field file path as given: absolute, else relative to the working
    directory, else relative to the repository (where missions/ lives)."""
    p = Path(path).expanduser()
    if p.is_absolute() or p.exists():
        return str(p)
    in_repo = REPO_ROOT / p
    return str(in_repo) if in_repo.exists() else str(p)


def _cm(xy) -> list[float]:
    """A point in cm as plain, rounded numbers."""
    return [round(float(xy[0]), 3), round(float(xy[1]), 3)]


class SimDriver(SimulatedDriver):
    NAME = "sim"
    DESCRIPTION = "pymunk simulation of the field and the robot (motors, ultrasonic, colour, launcher)"
    # what a randomized sweep trial changes beside the seed (`sweep --randomize`, the
    # default without --field); a user's --set of the same key wins
    SWEEP_SETTINGS: ClassVar[dict] = {"randomize": True}
    SETTINGS = (
        Setting("field", "str", DEFAULT_FIELD, "", "field file (missions/fields/*.yaml); a relative path is "
             "looked up in the working directory, then in the repository"),
        Setting("seed", "int", 1, "", "seed of every random draw of the world (start pose, noise, slip, shots)",
                min=0),
        Setting("view", "bool", False, "", "open a live window (pygame) while the run goes"),
        Setting("randomize", "bool", False, "", "draw a random competition layout from the seed (start corner, "
             "target, launch point, obstacles) on the field's size; what sweeps do"),
        Setting("random_obstacles", "int", 2, "", "obstacles in a random layout (the difficulty)", min=0, max=12),
    ) + _model_settings()

    def __init__(self, **settings):
        super().__init__(**validate_values(self.SETTINGS, settings, "driver sim"))
        self.geometry = Geometry()
        self.field: Field | None = None
        self.world = None  # the pymunk World, made at start()
        self._pending_field = False
        self.view = None

    def bind(self, robot) -> None:
        super().bind(robot)
        self.geometry = robot.geometry

    def model(self) -> SimModel:
        names = {f.name for f in dataclasses.fields(SimModel)}
        return SimModel(**{k: v for k, v in self.settings.items() if k in names})

    def start(self) -> None:
        self.field = load_field(resolve_field_path(self.settings["field"]))
        if self.settings.get("randomize"):
            import numpy as np

            from .layout import random_layout

            rng = np.random.default_rng([self.settings["seed"], 0x1A7])  # apart from the world's streams
            self.field = random_layout(self.field, rng, self.settings["launcher_range_cm"],
                                       self.settings["random_obstacles"])
        from .world import World  # pymunk loads with the first world, not with the registry

        self.world = World(self.field, self.geometry, self.model(), seed=self.settings["seed"])
        self._pending_field = True      # the field event goes out with the first events
        self.view = None
        if self.settings.get("view"):
            from .view import LiveView

            try:
                self.view = LiveView(self.field)
            except Exception as exc:  # no display, no pygame: the run goes on without a window
                raise DriverError(f"driver sim: cannot open the view: {exc}") from None

    def _w(self):
        if self.world is None:
            raise DriverError("driver sim: start() was not called")
        return self.world

    def read(self) -> SensorFrame:
        w = self.world if self.world is not None else self._w()   # every cycle: the short way first
        left, right = w.colours()
        return SensorFrame(w.time, w.tacho_counts(), float(w.ultrasonic_cm()), {"left": left, "right": right})

    def command(self, speeds: dict[str, float]) -> None:
        w = self._w()
        for motor, dps in speeds.items():
            if motor not in MOTORS:
                raise DriverError(f"driver sim: no motor '{motor}' (motors: {', '.join(MOTORS)})")
            w.set_motor_speed(motor, dps)

    def advance(self, dt: float) -> None:
        w = self._w()
        w.step(dt)
        if self.view is not None:
            est = self.robot.pose if self.robot is not None and self.robot.has("odometer") else None
            self.view.update(w.time, w.true_pose(), est)

    def stop_all(self) -> None:
        if self.world is not None:
            for motor in MOTORS:
                self.world.set_motor_speed(motor, 0.0)

    def true_pose(self) -> Pose | None:
        """Ground truth; None before start() (a run that failed to start)."""
        return self.world.true_pose() if self.world is not None else None

    def simulated_world(self):
        """The pymunk world, for a hardware driver run against it (--fake-sysfs)."""
        return self.world

    def drain_events(self) -> list[dict]:
        if self.world is None:
            return []
        events = self.world.drain_events()
        if self._pending_field:
            self._pending_field = False
            events.insert(0, self.field_event())
        return events

    def stats(self) -> dict:
        out = self.world.stats() if self.world is not None else {"shots": 0, "hits": 0, "collisions": 0}
        if self.field is not None:
            f = self.field
            out["world"] = {"start_corner": f.start_corner, "obstacles": len(f.obstacles),
                            "target": list(f.targets[0].center_tiles) if f.targets else None,
                            "launch_point": list(f.launch_point_tiles) if f.launch_point_tiles else None}
        return out

    def start_pose(self) -> Pose | None:
        """The field's fixed start pose (`start: {pose: ...}`), where the robot was put
        and believes it is; None for a random start or layout, or before start().
        A placement error (`error_cm`) moves the true pose only: the robot does not know it."""
        f = self.field
        if f is None or f.start_random or f.start_pose_tiles is None:
            return None
        x, y, theta = f.start_pose_tiles
        return Pose(x * f.tile_cm, y * f.tile_cm, theta)

    def field_event(self) -> dict:
        """The field as the trace's `field` event (docs/trace.md), in cm: what a
        viewer of the trace (the web monitor, an MCAP export) draws."""
        f = self.field
        obstacles = [{"kind": "cylinder", "center": _cm(ob.center_cm), "radius_cm": round(ob.radius_cm, 3)}
                     if isinstance(ob, Cylinder) else
                     {"kind": "box", "center": _cm(ob.center_cm), "size_cm": _cm(ob.size_cm),
                      "angle_deg": round(ob.angle_deg, 3)} for ob in f.obstacles]
        launch = f.launch_point_tiles
        return {"kind": "field", "size_cm": _cm((f.width_cm, f.height_cm)), "tile_cm": f.tile_cm,
                "gridline_width_cm": f.gridline_width_cm, "start_corner": f.start_corner,
                "obstacles": obstacles,
                "targets": [{"center": _cm(t.center_cm), "radius_cm": round(t.radius_cm, 3)} for t in f.targets],
                "launch_point": _cm((launch[0] * f.tile_cm, launch[1] * f.tile_cm)) if launch else None}

    def layout(self) -> dict:
        """The world's layout as plain data in cm (field frame), for pictures drawn
        without this plugin (a sweep's end poses): the size, the obstacles as circles
        [x, y, r] and polygons [[x, y], ...], the targets [x, y, r]. Empty before start()."""
        f = self.field
        if f is None:
            return {}
        obstacles = [{"circle": [*_cm(ob.center_cm), round(ob.radius_cm, 3)]} if isinstance(ob, Cylinder)
                     else {"polygon": [_cm(c) for c in ob.corners_cm()]} for ob in f.obstacles]
        launch = f.launch_point_tiles
        return {"size_cm": _cm((f.width_cm, f.height_cm)), "tile_cm": f.tile_cm, "start_corner": f.start_corner,
                "obstacles": obstacles,
                "targets": [[*_cm(t.center_cm), round(t.radius_cm, 3)] for t in f.targets],
                "launch_point_cm": _cm((launch[0] * f.tile_cm, launch[1] * f.tile_cm)) if launch else None}

    def map_hints(self) -> dict:
        f = self.field or load_field(resolve_field_path(self.settings["field"]))
        hints = {"start_corner": f.start_corner, "field_size": list(f.size_tiles),
                 "targets": [list(t.center_tiles) for t in f.targets], "balls": self.settings["balls"]}
        if f.targets:
            hints["target"] = list(f.targets[0].center_tiles)
        if f.launch_point_tiles is not None:
            hints["launch_point"] = list(f.launch_point_tiles)
        return hints

    def write_outputs(self, out_dir: str, history: dict) -> list[str]:
        from .plot import plot_trajectory   # matplotlib only when a picture is asked for

        if self.field is None:
            return []
        history = dict(history)
        if self.world is not None:
            history.setdefault("shots", self.world.shots)
            history.setdefault("collisions", self.world.collisions)
        os.makedirs(out_dir, exist_ok=True)
        path = os.path.join(out_dir, "trajectory.png")
        try:
            plot_trajectory(path, self.field, history)
        except BaseException:  # a full disk, Ctrl-C: no half picture left behind
            try:
                os.remove(path)
            except OSError:
                pass
            raise
        return [path]

    def reset(self) -> None:
        self.world = None

    def close(self) -> None:
        if self.view is not None:
            self.view.close()
