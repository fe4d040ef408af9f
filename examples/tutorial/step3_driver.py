"""Tutorial step 3: a driver.

A driver gives the control loop the robot's sensors (`read`) and takes its
motor commands (`command`, `stop_all`). This one is a simulator with no
physics: the wheels turn exactly as commanded, so a mission's logic can be
tested in milliseconds. Because it simulates, it subclasses
`SimulatedDriver` and also moves its world (`advance`) and knows the truth
(`true_pose`). A hardware driver subclasses `Driver` and does neither.
"""
import math

from executive import MOTORS, Pose, SensorFrame, Setting, SimulatedDriver


class Kinematic(SimulatedDriver):
    NAME = "kinematic"
    DESCRIPTION = "wheels follow their commands exactly; no physics, no noise, no walls"
    SETTINGS = (Setting("start", "list", [45.72, 45.72, 0.0], "cm, cm, deg", "the true start pose"),
                Setting("seed", "int", 0, description="accepted like a simulator's; nothing is random"))

    def start(self):
        self.t = 0.0
        self.speeds = {m: 0.0 for m in MOTORS}
        self.angles = {m: 0.0 for m in MOTORS}
        self.truth = Pose(*self.settings["start"])

    def read(self):
        tacho = {m: int(math.floor(a)) for m, a in self.angles.items()}
        return SensorFrame(self.t, tacho, 255.0, {"left": 50.0, "right": 50.0})

    def command(self, speeds):
        self.speeds.update(speeds)

    def stop_all(self):
        self.speeds = {m: 0.0 for m in MOTORS}

    def advance(self, dt):
        g = self.robot.geometry
        for m, s in self.speeds.items():
            self.angles[m] += s * dt
        r = g.wheel_diameter_cm / 2
        dl = math.radians(self.speeds["left"] * dt) * r
        dr = math.radians(self.speeds["right"] * dt) * r
        d, dtheta = (dl + dr) / 2, math.degrees((dl - dr) / g.wheelbase_cm)
        mid = math.radians(self.truth.theta_deg + dtheta / 2)
        self.truth = Pose(self.truth.x_cm + d * math.sin(mid), self.truth.y_cm + d * math.cos(mid),
                          (self.truth.theta_deg + dtheta) % 360)
        self.t += dt

    def true_pose(self):
        return self.truth


def register(registry):
    registry.add_module(Kinematic)
