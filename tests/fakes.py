"""A scripted fake robot for engine tests: kinematic wheels, no physics."""
import math

from executive import (Behaviour, OdometryCorrector, Pose, Port, Registry, SensorFrame, Setting, SimulatedDriver,
                       Status)
from executive.leaves import register as register_core
from executive.testkit import NullDriver


class Hardware(NullDriver):
    """A driver that does not simulate: a real robot's (no ground truth, the wall clock)."""

    NAME = "hardware"


class KinematicDriver(SimulatedDriver):
    """Wheels follow their commands at once; the pose is integrated exactly."""

    NAME = "kinematic"
    SETTINGS = (Setting("seed", "int", 0, description="unused; accepted like a simulator's"),)

    def bind(self, robot):
        super().bind(robot)
        self.speeds = {"left": 0.0, "right": 0.0, "m1": 0.0, "m2": 0.0}
        self.angle = {m: 0.0 for m in self.speeds}
        self.t = 0.0
        self.truth = Pose()
        self.stop_calls = 0
        self.log = []  # (t, speeds) as applied, to check what the motors did

    def read(self):
        return SensorFrame(self.t, {m: int(math.floor(a)) for m, a in self.angle.items()}, 100.0,
                           {"left": 50.0, "right": 50.0})

    def command(self, speeds):
        self.speeds.update(speeds)

    def advance(self, dt):
        g = self.robot.geometry
        self.log.append((self.t, dict(self.speeds)))
        for m, s in self.speeds.items():
            self.angle[m] += s * dt
        r = g.wheel_diameter_cm / 2
        dl = math.radians(self.speeds["left"] * dt) * r
        dr = math.radians(self.speeds["right"] * dt) * r
        d, dth = (dl + dr) / 2, math.degrees((dl - dr) / g.wheelbase_cm)
        mid = math.radians(self.truth.theta_deg + dth / 2)
        self.truth = Pose(self.truth.x_cm + d * math.sin(mid), self.truth.y_cm + d * math.cos(mid),
                          (self.truth.theta_deg + dth) % 360)
        self.t += dt

    def stop_all(self):
        self.stop_calls += 1
        for m in self.speeds:
            self.speeds[m] = 0.0

    def true_pose(self):
        return self.truth

    def stats(self):
        return {"shots": 0, "hits": 0, "collisions": 0}


class Explode(Behaviour):
    TYPE = "explode"
    DESCRIPTION = "drives, then raises after some ticks (to test clean stops)"
    PORTS = (Port("after", "int", 3, description="ticks before raising"),)

    def initialise(self):
        self.n = 0

    def update(self):
        self.n += 1
        self.robot.drive(300, 300)
        if self.n >= self.param("after"):
            raise RuntimeError("boom")
        return Status.RUNNING


class Spin(Behaviour):
    """Drives forever; records terminate() calls (to test preemption)."""

    TYPE = "spin"
    terminated = []

    def update(self):
        self.robot.drive(200, 200)
        return Status.RUNNING

    def terminate(self, new_status):
        Spin.terminated.append(new_status)
        if self.robot is not None:
            self.robot.drive(0, 0)


class Counter(OdometryCorrector):
    """A service that counts its calls (to test the service schedule)."""

    NAME = "counter"

    def bind(self, robot):
        super().bind(robot)
        self.calls = 0

    active = True

    def pause(self, owner):
        pass

    def resume(self, owner):
        pass

    def update(self, frame, now):
        self.calls += 1


def fake_registry() -> Registry:
    from plugins.odometry.odometer import MidpointOdometer  # the real odometer module

    reg = Registry()
    register_core(reg)
    for cls in (Explode, Spin):
        reg.add_behaviour(cls)
    reg.add_module(KinematicDriver)
    reg.add_module(MidpointOdometer)
    reg.add_module(Counter)
    from plugins.motion.behaviours import Drive, Rotate, Stop

    for cls in (Drive, Rotate, Stop):
        reg.add_behaviour(cls)
    return reg
