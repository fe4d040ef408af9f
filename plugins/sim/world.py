"""The simulated world: a pymunk 2-D top view of the field and the robot.

Pure simulation: no executive clock, no py_trees, no I/O. Units are the
project's (cm, s, degrees; pymunk masses in kg, so forces in kg·cm/s²).
Field frame and headings as docs/conventions.md; pymunk's body angle φ is the usual
counter-clockwise angle from +x, so φ = 90° − θ.

Model (defaults in `SimModel`, docs/conventions.md):

* Robot: a dynamic box (body_length_cm × body_width_cm, mass_kg) centred on
  the axle; two wheels at ±wheelbase/2 across it. Each wheel grips the floor
  through a pymunk PivotJoint to a kinematic "track" body whose velocity is
  the velocity the wheel's contact point would have if it rolled without
  slipping. The joint has max_bias 0 (velocity only) and max_force μ·m·g/2,
  the wheel's friction circle: it gives the longitudinal traction and the
  lateral grip together, and when the robot is pushed against a wall the
  joint saturates, the wheel slips and the robot stops at the wall while the
  motor (and its tachometer) keeps turning. Targets use the mid-sub-step
  heading, so an arc is integrated with the midpoint rule. Chipmunk moves a
  body with the velocity it solved in the previous step, so the targets set
  in a sub-step are the wheels' mean speeds over the next one, and a command
  change in between is added to the body's velocity: in free motion the
  ground follows the tachometers exactly, whatever the sub-step.
* Time: `step(dt)` runs whole sub-steps of 1/physics_hz (100 Hz by default;
  the kinematics above do not depend on it, contacts get firmer with more);
  the physics lags the asked time by less than one sub-step. While nothing
  moves and nothing is commanded, the physics is skipped.
* Motors: speed commands (°/s) followed with an acceleration limit and a
  speed limit; the shaft angle integrates the speed, the tachometer is
  floor(shaft angle) in whole degrees. The tachometer counts the motor, not
  the ground.
* Systematic errors: the true wheel diameters are the nominal one times
  left/right_diameter_factor; the true wheelbase is nominal × wheelbase_factor.
* Random slip: every slip_period_s each wheel's rim speed is multiplied by
  (1 − |N(0, slip_sigma)|) (a fresh draw per wheel; slip_period_s 0 draws
  every sub-step). The mean loss is slip_sigma·√(2/π) of the travel.
* Ultrasonic: us_rays rays over ±us_cone_deg from the sensor
  (geometry.ultrasonic_offset_cm ahead of the axle), against walls and
  obstacles only; the nearest hit is the true distance. A sample is, with
  probability us_valid_fraction, round(true + N(0, us_sigma_cm)) clamped to
  [us_min_cm, us_max_cm] (a true distance beyond us_max_cm reads us_max_cm),
  else us_max_cm (255). A new sample is taken when us_period_s has elapsed
  since the last one, at the moment it is asked for; otherwise the previous
  value is returned.
* Colour: two sensors colour_behind_cm behind the axle, ±separation/2 to the
  sides. Reflected light = floor + (line − floor)·f + N(0, colour_sigma),
  rounded and clamped to 0..100, where f is the fraction of a circular
  footprint (colour_footprint_cm radius) on a gridline; near a crossing the
  two line fractions combine as fx + fy − fx·fy. Sample period as above.
* Launcher (m1, m2 shaft angles relative to their start angles, "rest"):
  m2 at ≥ +cock_deg cocks the bow; the string is still wound until m2 is back
  at ≤ cock_deg/4 (the design's "reverse M2"). m1 at ≤ −load_deg pushes a
  ball from the magazine into the bow; m1 at ≥ +fire_deg trips the trigger.
  Each m1 action happens once per excursion: m1 must come back past half the
  threshold toward rest before it can happen again. A trip with the bow
  cocked, the string free and a ball loaded fires: the ball leaves the axle
  centre along heading + N(0, angle σ) and lands range + N(0, range σ) away
  (stopped at the first wall or obstacle on the way when launcher_blocked);
  it hits when it lands within a target's radius.
* Collisions: a contact start between the robot and a wall or obstacle is
  recorded unless the robot let go of that shape less than
  collision_debounce_s before (a robot pushing against a wall chatters).

Randomness: one seed; numpy's SeedSequence spawns an independent stream per
noise source (start pose, slip, ultrasonic, colour, launcher), so sampling a
sensor more or less often changes neither the start pose nor the slip.
"""
from __future__ import annotations

import math
from functools import partial
from math import cos, sin

import numpy as np
import pymunk

from executive import Geometry, Pose, advance, wrap360

from .field import Box, Field, draw_start_pose
from .model import SimModel

# Deliberate fast path into pymunk's private Chipmunk bindings (the raw
# segment query is 5x cheaper than Space.segment_query_first; direct velocity
# calls skip pymunk's property wrappers). pymunk does not promise these names:
# where a build lacks `_chipmunk_cffi`, `Space._space` or `Body._body`, the
# classes below fall back to pymunk's public API, which gives the same
# numbers (the same Chipmunk calls underneath; test_sensors and test_drive
# compare the two paths).
try:
    from pymunk._chipmunk_cffi import ffi as _ffi, lib as _lib
except ImportError:  # pragma: no cover - other pymunk builds
    _ffi = _lib = None

G_CM_S2 = 981.0
MOTORS = ("left", "right", "m1", "m2")
_LEFT, _RIGHT, _M1, _M2 = range(4)
_DRIVES = (_LEFT, _RIGHT)
SIDES = ("left", "right")

_ROBOT_TYPE, _STATIC_TYPE = 1, 2
_ROBOT_CAT, _STATIC_CAT = 0b01, 0b10
_WALL_THICKNESS_CM = 5.0     # thick walls: nothing tunnels through in one sub-step
_EPS_T = 1e-9
_CLEAR_CM = 1e-6         # margin of line_fractions' quick test, far above float rounding


class _Draws:
    """Standard normals and uniforms from one generator, drawn in blocks (a numpy
    call per value would cost more than the physics); `normal()` and `uniform()`
    each return the next value of their own stream, a new block drawn only when
    the last one is used up."""

    BLOCK = 1024

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.normal = self._stream(rng.standard_normal).__next__
        self.uniform = self._stream(rng.random).__next__

    def _stream(self, draw):
        while True:
            yield from draw(self.BLOCK).tolist()


class _RayCaster:
    """Nearest hit of a segment against the static shapes (never the robot)."""

    def __init__(self, space: pymunk.Space):
        self.space = space
        self.filter = pymunk.ShapeFilter(categories=pymunk.ShapeFilter.ALL_CATEGORIES(), mask=_STATIC_CAT)
        cp_space = getattr(space, "_space", None)   # pymunk-private handle: the fast path above
        self._raw = _lib is not None and cp_space is not None
        if self._raw:
            self._cp_space = cp_space
            self._info = _ffi.new("cpSegmentQueryInfo *")
            self._cp_filter = _ffi.new("cpShapeFilter *", tuple(self.filter))[0]

    def nearest(self, start: tuple[float, float], ends) -> float:
        """Smallest hit fraction over the segments from start to each end; 1.0 when none hits."""
        best = 1.0
        if self._raw:
            query, cp_space, flt, info = _lib.cpSpaceSegmentQueryFirst, self._cp_space, self._cp_filter, self._info
            for end in ends:
                query(cp_space, start, end, 0.0, flt, info)   # a miss leaves info.alpha at 1.0
                alpha = info.alpha
                if alpha < best:
                    best = alpha
            return best
        for end in ends:
            hit = self.space.segment_query_first(start, end, 0.0, self.filter)
            if hit is not None and hit.alpha < best:
                best = hit.alpha
        return best

    def first_shape(self, start, end):
        info = self.space.segment_query_first(start, end, 0.0, self.filter)
        return (info.shape, info.alpha) if info is not None else (None, 1.0)


class _HotCalls:
    """The Chipmunk calls of the sub-step loop, made directly when this pymunk
    build exposes them: its property wrappers cost more than the physics
    (pymunk 7.4: 0.7 µs per velocity set through the property, 0.2 µs direct).
    The step itself too: Space.step's wrapper checks new bodies' masses and runs
    the adds, removes and post-step callbacks queued during a step, none of
    which this world has once it is built (its collision callbacks only record);
    the wrapper cost as much as Chipmunk's step."""

    def __init__(self, body: pymunk.Body, tracks: list[pymunk.Body], space: pymunk.Space):
        # pymunk-private handles: the fast path described at the imports
        if _lib is not None and all(hasattr(b, "_body") for b in (body, *tracks)) and hasattr(space, "_space"):
            cp = body._body
            get_position = _lib.cpBodyGetPosition

            def position() -> tuple[float, float]:
                p = get_position(cp)
                return p.x, p.y
            self.position = position
            self.step = partial(_lib.cpSpaceStep, space._space)
            self.angle = partial(_lib.cpBodyGetAngle, cp)
            self.angular_velocity = partial(_lib.cpBodyGetAngularVelocity, cp)
            self.set_angular_velocity = partial(_lib.cpBodySetAngularVelocity, cp)
            get_velocity = _lib.cpBodyGetVelocity

            def velocity() -> tuple[float, float]:
                v = get_velocity(cp)
                return v.x, v.y
            self.velocity = velocity
            self.set_velocity = partial(_lib.cpBodySetVelocity, cp)
            self.set_track_velocity = [partial(_lib.cpBodySetVelocity, t._body) for t in tracks]
        else:  # other pymunk builds (and a test)
            self.position = lambda: tuple(body.position)
            self.step = space.step
            self.angle = lambda: body.angle
            self.angular_velocity = lambda: body.angular_velocity
            self.set_angular_velocity = partial(setattr, body, "angular_velocity")
            self.velocity = lambda: tuple(body.velocity)
            self.set_velocity = partial(setattr, body, "velocity")
            self.set_track_velocity = [partial(setattr, t, "velocity") for t in tracks]


def _strip_fraction(u: float, half_width: float, r: float) -> float:
    """Fraction of a disc of radius r, centred u from a strip's centre line,
    that lies on the strip |s| <= half_width."""
    if r <= 0.0:
        return 1.0 if abs(u) <= half_width else 0.0
    if abs(u) >= half_width + r:
        return 0.0

    def beyond(d: float) -> float:  # area of the disc at signed distance > d from its centre
        if d <= -r:
            return math.pi * r * r
        if d >= r:
            return 0.0
        return r * r * math.acos(d / r) - d * math.sqrt(r * r - d * d)

    return (beyond(-half_width - u) - beyond(half_width - u)) / (math.pi * r * r)


class World:
    """The field, the robot and its sensors; advanced with `step(dt)`."""

    def __init__(self, field: Field, geometry: Geometry | None = None, model: SimModel | None = None,
                 seed: int = 1):
        self.field = field
        self.geometry = geometry = geometry or Geometry()
        self.model = m = model or SimModel()
        self.seed = seed
        streams = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5)]
        start_rng = streams[0]
        self._slip_draws, self._us_draws, self._colour_draws, self._launch_draws = map(_Draws, streams[1:])

        self._h = 1.0 / m.physics_hz
        self._t = 0.0                 # time asked for (sum of step dts)
        self._frame_cache = None      # (x, y, cos φ, sin φ) of the body, valid until the next step
        self._n_sub = 0               # sub-steps done
        self._t_sub = 0.0             # time at the end of the current sub-step
        self._events: list[dict] = []
        self.shots: list[dict] = []
        self.collisions: list[dict] = []

        # true drive geometry
        d = geometry.wheel_diameter_cm
        self._cm_per_deg = (math.pi * d * m.left_diameter_factor / 360.0,
                            math.pi * d * m.right_diameter_factor / 360.0)
        self._half_base = 0.5 * geometry.wheelbase_cm * m.wheelbase_factor

        # motors: commanded speed, speed, shaft angle (deg), limits
        self._cmd = [0.0] * 4
        self._speed = [0.0] * 4
        self._mean = [0.0] * 4        # mean speed over the current sub-step
        self._aim = [0.0, 0.0]        # wheel shaft speeds the body's velocity was solved for
        self._angle = [0.0] * 4
        self._max_dps = [m.drive_max_dps] * 2 + [m.launcher_max_dps] * 2
        self._dv = [m.drive_accel_dps2 * self._h] * 2 + [m.launcher_accel_dps2 * self._h] * 2
        self._slip = [1.0, 1.0]
        self._slip_every = max(1, round(m.slip_period_s * m.physics_hz))

        self._build_space()
        self.radius_cm = math.hypot(m.body_length_cm / 2.0, m.body_width_cm / 2.0)
        self.start_pose = draw_start_pose(field, start_rng, clearance_cm=self.radius_cm + 0.5)
        self.place(self.start_pose)

        self._init_sensors()

        # launcher
        self.balls_left = m.balls
        self.cocked = False
        self.loaded = False
        self._load_armed = True
        self._fire_armed = True

    # --- construction -------------------------------------------------------
    def _init_sensors(self) -> None:
        m, field, geometry = self.model, self.field, self.geometry
        self._us_reach = m.us_max_cm + 1.0
        self._us_rays = [(self._us_reach * math.cos(a), self._us_reach * math.sin(a))
                         for a in self._cone_offsets()]
        self._us_value: int | None = None
        self._us_t = -math.inf
        self._us_true_frame: tuple | None = None   # the frame the last cast was made from
        self._us_true = 0.0
        self._colour_value = [0.0, 0.0]
        self._colour_t = -math.inf
        half_w = field.gridline_width_cm / 2.0
        # what line_fractions needs, looked up once: tile, tiles across, line half-width, footprint
        self._lines = (field.tile_cm, *field.size_tiles, half_w, m.colour_footprint_cm,
                       half_w + m.colour_footprint_cm)
        self._colour_offsets = (geometry.colour_behind_cm, geometry.colour_separation_cm / 2.0)

    def _build_space(self) -> None:
        m, f = self.model, self.field
        self.space = space = pymunk.Space()
        space.iterations = 10
        static = space.static_body
        self._labels: dict = {}
        r, w, h = _WALL_THICKNESS_CM / 2.0, f.width_cm, f.height_cm
        # segments of radius r whose inner faces are the field boundary
        for a, b in (((-r, -r), (w + r, -r)), ((w + r, -r), (w + r, h + r)),
                     ((w + r, h + r), (-r, h + r)), ((-r, h + r), (-r, -r))):
            self._add_static(pymunk.Segment(static, a, b, r), "wall")
        for i, ob in enumerate(f.obstacles):
            if isinstance(ob, Box):
                shape = pymunk.Poly(static, ob.corners_cm())
                label = f"box {i}"
            else:
                shape = pymunk.Circle(static, ob.radius_cm, ob.center_cm)
                label = f"cylinder {i}"
            self._add_static(shape, label)

        self.body = body = pymunk.Body(m.mass_kg, pymunk.moment_for_box(m.mass_kg, (m.body_length_cm,
                                                                                   m.body_width_cm)))
        shape = pymunk.Poly.create_box(body, (m.body_length_cm, m.body_width_cm))
        shape.friction, shape.elasticity = 0.5, 0.0
        shape.collision_type = _ROBOT_TYPE
        shape.filter = pymunk.ShapeFilter(categories=_ROBOT_CAT)
        space.add(body, shape)

        # wheel grip: body-local +x is forward, +y is the robot's left
        grip = m.wheel_friction * m.mass_kg * G_CM_S2 / 2.0
        self._tracks = []
        for side_y in (self._half_base, -self._half_base):
            track = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            joint = pymunk.PivotJoint(body, track, (0.0, side_y), (0.0, 0.0))
            joint.max_bias = 0.0
            joint.max_force = grip
            space.add(track, joint)
            self._tracks.append(track)

        self._hot = hot = _HotCalls(body, self._tracks, space)
        # the calls of every moving sub-step, unpacked at once
        self._drive_calls = (hot.angle, hot.angular_velocity, *hot.set_track_velocity, hot.step)
        self._rays = _RayCaster(space)
        self._touching: dict = {}        # shape -> open contacts
        self._let_go: dict = {}          # shape -> time of the last separation
        space.on_collision(_ROBOT_TYPE, _STATIC_TYPE, begin=self._on_begin, separate=self._on_separate)

    def _add_static(self, shape, label: str) -> None:
        shape.friction, shape.elasticity = 1.0, 0.0
        shape.collision_type = _STATIC_TYPE
        shape.filter = pymunk.ShapeFilter(categories=_STATIC_CAT)
        self.space.add(shape)
        self._labels[shape] = label

    def place(self, pose: Pose) -> None:
        """Put the robot at rest at a pose (the start; tests and set-up scenes)."""
        self.body.position = (pose.x_cm, pose.y_cm)
        self.body.angle = math.radians(90.0 - pose.theta_deg)
        self.body.velocity = (0.0, 0.0)
        self.body.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.body)
        self._frame_cache = None
        self._at_rest = True
        self._aim = [0.0, 0.0]        # the body is still, whatever the wheels do

    def _cone_offsets(self) -> list[float]:
        n, half = self.model.us_rays, math.radians(self.model.us_cone_deg)
        if n == 1:
            return [0.0]
        return [-half + 2.0 * half * k / (n - 1) for k in range(n)]

    # --- motors -------------------------------------------------------------
    def set_motor_speed(self, motor: str, dps: float) -> None:
        """Command a motor's shaft speed in °/s (clamped to its limit)."""
        i = MOTORS.index(motor)
        lim = self._max_dps[i]
        self._cmd[i] = max(-lim, min(lim, float(dps)))

    def tacho_deg(self, motor: str) -> int:
        """Tachometer count: whole degrees the shaft has turned (floor)."""
        return math.floor(self._angle[MOTORS.index(motor)])

    def tacho_counts(self) -> dict[str, int]:
        """Every motor's tachometer count at once (the driver reads them each cycle)."""
        left, right, m1, m2 = self._angle
        return {"left": math.floor(left), "right": math.floor(right), "m1": math.floor(m1), "m2": math.floor(m2)}

    def motor_angle_deg(self, motor: str) -> float:
        return self._angle[MOTORS.index(motor)]

    def motor_speed_dps(self, motor: str) -> float:
        return self._speed[MOTORS.index(motor)]

    # --- time -----------------------------------------------------------------
    @property
    def time(self) -> float:
        return self._t

    def step(self, dt: float) -> None:
        """Advance the world by dt seconds (in sub-steps of 1/physics_hz)."""
        if dt < 0:
            raise ValueError(f"step: dt must be >= 0, got {dt}")
        self._t += dt
        self._frame_cache = None
        due = int(self._t * self.model.physics_hz + 1e-6)
        if self._at_rest and not any(self._cmd) and not any(self._speed):
            self._n_sub = max(self._n_sub, due)   # nothing moves: skip the physics
            return
        while self._n_sub < due:
            self._n_sub += 1
            self._t_sub = self._n_sub * self._h   # the time events in this sub-step carry
            self._substep()

    def _substep(self) -> None:
        h, speed, cmd, mean, aim = self._h, self._speed, self._cmd, self._mean, self._aim
        # the launcher's motors are still most of the time: their loop is skipped then
        # (a still motor's shaft does not turn; only the drive motors' mean speeds are used)
        if speed[_M1] or cmd[_M1] or speed[_M2] or cmd[_M2]:
            if self._turn_shafts(range(4), h):
                self._launcher_update()
        else:
            self._turn_shafts(_DRIVES, h)

        # Chipmunk first moves a body with the velocity it solved in the previous
        # step, then solves the new one. So the wheel targets set now drive the
        # NEXT sub-step: they are the wheels' mean speeds over it (self._aim).
        # A command given since then changes this sub-step's speeds: add the
        # difference to the body's velocity so the ground follows the shafts.
        mean_left, mean_right = mean[_LEFT], mean[_RIGHT]
        if mean_left != aim[0] or mean_right != aim[1]:
            self._reaim(mean_left - aim[0], mean_right - aim[1])
        if self._n_sub % self._slip_every == 0:
            sigma = self.model.slip_sigma
            if sigma > 0.0:
                draw = self._slip_draws.normal
                self._slip = [1.0 - min(abs(draw()) * sigma, 1.0), 1.0 - min(abs(draw()) * sigma, 1.0)]
        aim[0] = aim_left = speed[_LEFT] if speed[_LEFT] == cmd[_LEFT] else self._next_mean_speed(_LEFT)
        aim[1] = aim_right = speed[_RIGHT] if speed[_RIGHT] == cmd[_RIGHT] else self._next_mean_speed(_RIGHT)
        (cm_left, cm_right), (slip_left, slip_right) = self._cm_per_deg, self._slip
        v_left = aim_left * cm_left * slip_left
        v_right = aim_right * cm_right * slip_right
        if v_left == 0.0 and v_right == 0.0 and self._at_rest:
            return
        get_angle, get_angular_velocity, set_left, set_right, step = self._drive_calls
        phi = get_angle() + get_angular_velocity() * h      # where this step's move leaves it
        half_base = self._half_base
        omega = (v_right - v_left) / (2.0 * half_base)     # counter-clockwise, rad/s
        v = 0.5 * (v_left + v_right)
        mid = phi + 0.5 * omega * h                        # midpoint rule for the arc
        vx, vy = v * cos(mid), v * sin(mid)
        # contact-point velocity of a rigid body: v_centre + ω × r_wheel
        spin = omega * half_base
        cx, cy = spin * cos(phi), spin * sin(phi)
        set_left((vx - cx, vy - cy))
        set_right((vx + cx, vy + cy))
        step(h)
        if v_left == 0.0 and v_right == 0.0:
            bx, by = self._hot.velocity()
            self._at_rest = abs(bx) + abs(by) < 1e-9 and abs(get_angular_velocity()) < 1e-9
        else:
            self._at_rest = False

    def _turn_shafts(self, motors, h: float) -> bool:
        """Each motor's speed toward its command (acceleration-limited) and its shaft
        turned by the mean speed over the sub-step; whether a launcher shaft turned."""
        speed, angle, cmd, dv, mean = self._speed, self._angle, self._cmd, self._dv, self._mean
        launcher_moved = False
        for i in motors:
            v, c = speed[i], cmd[i]
            if v != c:
                step = dv[i]
                nv = v + step if c > v + step else v - step if c < v - step else c
                speed[i] = nv
                v = 0.5 * (v + nv)   # the shaft turns by the mean speed over the sub-step
            mean[i] = v
            if v:
                angle[i] += v * h
                launcher_moved = launcher_moved or i >= _M1
        return launcher_moved

    def _reaim(self, d_left_dps: float, d_right_dps: float) -> None:
        """Add a change of the wheels' speeds for this sub-step to the body's motion:
        the turn rate changes by dω, the velocity turns with the midpoint heading
        (by dω·h/2) and gains the change of the centre's speed along it."""
        d_left = d_left_dps * self._cm_per_deg[0] * self._slip[0]
        d_right = d_right_dps * self._cm_per_deg[1] * self._slip[1]
        d_omega = (d_right - d_left) / (2.0 * self._half_base)
        d_v = 0.5 * (d_left + d_right)
        hot = self._hot
        omega = hot.angular_velocity()
        mid = hot.angle() + 0.5 * (omega + d_omega) * self._h
        turn = 0.5 * d_omega * self._h
        c, s = math.cos(turn), math.sin(turn)
        vx, vy = hot.velocity()
        hot.set_velocity((vx * c - vy * s + d_v * math.cos(mid), vx * s + vy * c + d_v * math.sin(mid)))
        hot.set_angular_velocity(omega + d_omega)
        self._at_rest = False

    def _next_mean_speed(self, i: int) -> float:
        v, c = self._speed[i], self._cmd[i]
        if v == c:
            return v
        step = self._dv[i]
        return 0.5 * (v + (v + step if c > v + step else v - step if c < v - step else c))

    # --- pose -----------------------------------------------------------------
    def true_pose(self) -> Pose:
        hot = self._hot
        x, y = hot.position()
        return Pose(x, y, wrap360(90.0 - math.degrees(hot.angle())))

    def _frame(self) -> tuple[float, float, float, float]:
        """Axle centre and heading unit vector (sin θ, cos θ) = (cos φ, sin φ),
        computed once per step: every sensor sample of a cycle reuses it."""
        f = self._frame_cache
        if f is None:
            x, y = self._hot.position()
            phi = self._hot.angle()
            f = self._frame_cache = (x, y, math.cos(phi), math.sin(phi))
        return f

    # --- ultrasonic -------------------------------------------------------------
    def ultrasonic_cm(self) -> int:
        """The ultrasonic reading (whole cm), a new sample once per us_period_s."""
        m = self.model
        if self._us_value is not None and self._t - self._us_t < m.us_period_s - _EPS_T:
            return self._us_value
        self._us_t = self._t
        if self._us_draws.uniform() >= m.us_valid_fraction:
            self._us_value = int(m.us_max_cm)      # the echo was missed
            return self._us_value
        d = self.ultrasonic_true_cm()
        lo, hi = m.us_min_cm, m.us_max_cm
        reading = round(d + m.us_sigma_cm * self._us_draws.normal()) if d < hi else hi
        # min(max(reading, lo), hi) by comparisons: the calls cost as much as the rest of the sample
        reading = lo if lo > reading else reading
        self._us_value = int(hi if hi < reading else reading)
        return self._us_value

    def ultrasonic_true_cm(self) -> float:
        """Noise-free distance from the sensor to the nearest wall/obstacle in its cone
        (us_max_cm when nothing is in range). The walls and obstacles never move, so
        the rays are cast again only when the robot has (a robot standing still, when
        it fires, waits or is stuck, reuses its last cast)."""
        frame = self._frame()
        if frame != self._us_true_frame:
            self._us_true_frame, self._us_true = frame, self._cast_ultrasonic()
        return self._us_true

    def _cast_ultrasonic(self) -> float:
        """The rays of ultrasonic_true_cm, cast from where the robot is now."""
        x, y, c, s = self._frame()
        off = self.geometry.ultrasonic_offset_cm
        sx, sy = x + off * c, y + off * s
        # ray k points at pymunk angle φ − a_k (offsets a_k are clockwise, like headings)
        ends = [(sx + c * ca + s * sa, sy + s * ca - c * sa) for ca, sa in self._us_rays]
        return min(self._rays.nearest((sx, sy), ends) * self._us_reach, self.model.us_max_cm)

    # --- colour -------------------------------------------------------------
    def colour(self, side: str) -> float:
        """Reflected light (0..100) of the 'left' or 'right' colour sensor."""
        return self.colours()[SIDES.index(side)]

    def colours(self) -> list[float]:
        """Both colour sensors (left, right), a new sample once per colour_period_s."""
        m = self.model
        if self._t - self._colour_t >= m.colour_period_s - _EPS_T:
            self._colour_t = self._t
            draw = self._colour_draws.normal
            floor, span, sigma = m.colour_floor, m.colour_line - m.colour_floor, m.colour_sigma
            fl, fr = self.line_fractions()
            left = round(floor + span * fl + sigma * draw())
            right = round(floor + span * fr + sigma * draw())
            # clamped to 0..100 by comparisons: min(max()) cost as much as the rest of the sample
            self._colour_value = [float(left if 0 <= left <= 100 else 0 if left < 0 else 100),
                                  float(right if 0 <= right <= 100 else 0 if right < 0 else 100)]
        return self._colour_value

    def colour_sensor_positions(self) -> list[tuple[float, float]]:
        """Field positions of the left and right colour sensors."""
        x, y, fx, fy = self._frame()
        behind, half = self._colour_offsets
        bx, by = x - behind * fx, y - behind * fy
        lx, ly = -fy, fx            # the robot's left: heading turned 90° counter-clockwise
        return [(bx + half * lx, by + half * ly), (bx - half * lx, by - half * ly)]

    def line_fractions(self) -> list[float]:
        """Fraction of each sensor's footprint on a gridline (left, right)."""
        T, reach = self._lines[0], self._lines[5]
        x, y, hx, hy = self._frame()
        behind, half = self._colour_offsets
        # both sensors lie within half·|hy| across x and half·|hx| across y of the point
        # midway between them: when every gridline is farther than that plus the
        # footprint's reach in both directions, neither sees a line (most of the time)
        gx, gy = (x - behind * hx) % T, (y - behind * hy) % T
        ex, ey = half * abs(hy) + reach + _CLEAR_CM, half * abs(hx) + reach + _CLEAR_CM
        if ex < gx < T - ex and ey < gy < T - ey:
            return [0.0, 0.0]
        return self._line_fractions_exact()

    def _line_fractions_exact(self) -> list[float]:
        """line_fractions for any sensor position: each footprint against its nearest gridlines."""
        T, nx, ny, half_w, r, reach = self._lines
        out = []
        for px, py in self.colour_sensor_positions():
            kx, ky = round(px / T), round(py / T)
            ux, uy = px - kx * T, py - ky * T
            # most of the time the footprint is clear of both lines
            fx = _strip_fraction(ux, half_w, r) if abs(ux) < reach and 0 < kx < nx else 0.0
            fy = _strip_fraction(uy, half_w, r) if abs(uy) < reach and 0 < ky < ny else 0.0
            out.append(fx + fy - fx * fy)
        return out

    # --- launcher -------------------------------------------------------------
    def _launcher_update(self) -> None:
        m = self.model
        r1, r2 = self._angle[_M1], self._angle[_M2]
        if not self.cocked and r2 >= m.launcher_cock_deg:
            self.cocked = True
            self._launcher_event("cocked")
        if self._load_armed and r1 <= -m.launcher_load_deg:
            self._load_armed = False
            self._load()
        elif r1 > -0.5 * m.launcher_load_deg:
            self._load_armed = True
        if self._fire_armed and r1 >= m.launcher_fire_deg:
            self._fire_armed = False
            self._trigger()
        elif r1 < 0.5 * m.launcher_fire_deg:
            self._fire_armed = True

    @property
    def string_wound(self) -> bool:
        """m2 has not come back far enough to let the bow's elastic move freely."""
        return self._angle[_M2] > self.model.launcher_cock_deg / 4.0

    def _load(self) -> None:
        if self.loaded:
            self._launcher_event("already_loaded")
        elif self.balls_left == 0:
            self._launcher_event("magazine_empty")
        else:
            self.balls_left -= 1
            self.loaded = True
            self._launcher_event("loaded")

    def _trigger(self) -> None:
        if not self.cocked:
            self._launcher_event("not_cocked")
        elif self.string_wound:
            self._launcher_event("string_wound")
        elif not self.loaded:
            self.cocked = False
            self._launcher_event("dry_fire")
        else:
            self.cocked = self.loaded = False
            self._fire()

    def _launcher_event(self, action: str) -> None:
        self._events.append({"kind": "launcher", "t": self._t_sub, "action": action,
                             "balls_left": self.balls_left, "cocked": self.cocked, "loaded": self.loaded})

    def _fire(self) -> None:
        m = self.model
        pose = self.true_pose()
        draw = self._launch_draws.normal
        bearing = wrap360(pose.theta_deg + m.launcher_angle_sigma_deg * draw())
        flight = max(0.0, m.launcher_range_cm + m.launcher_range_sigma_cm * draw())
        lx, ly = advance(pose.x_cm, pose.y_cm, bearing, flight)
        blocked = None
        if m.launcher_blocked and flight > 0.0:
            shape, alpha = self._rays.first_shape((pose.x_cm, pose.y_cm), (lx, ly))
            if shape is not None:
                blocked = self._labels.get(shape, "wall")
                lx, ly = advance(pose.x_cm, pose.y_cm, bearing, flight * alpha)
        target, miss = None, None
        for k, tg in enumerate(self.field.targets):
            dist = math.hypot(lx - tg.center_cm[0], ly - tg.center_cm[1])
            if miss is None or dist < miss:
                target, miss = k, dist
        hit = blocked is None and target is not None and miss <= self.field.targets[target].radius_cm
        shot = {"kind": "shot", "t": self._t_sub, "from": [pose.x_cm, pose.y_cm], "heading": pose.theta_deg,
                "landed": [lx, ly], "hit": hit, "target": target if hit else None,
                "nearest_target": target, "miss_cm": miss, "blocked": blocked,
                "balls_left": self.balls_left}
        self.shots.append(shot)
        self._events.append(shot)

    # --- collisions -------------------------------------------------------------
    def _on_begin(self, arbiter, space, data) -> None:
        other = arbiter.shapes[1]
        open_contacts = self._touching.get(other, 0)
        self._touching[other] = open_contacts + 1
        if open_contacts:
            return
        if self._t_sub - self._let_go.get(other, -math.inf) < self.model.collision_debounce_s:
            return
        points = arbiter.contact_point_set.points
        if points:
            cx, cy = points[0].point_b
        else:
            cx, cy = self.body.position
        pose = self.true_pose()
        hit = {"kind": "collision", "t": self._t_sub, "x": cx, "y": cy, "what": self._labels.get(other, "?"),
               "robot": [pose.x_cm, pose.y_cm, pose.theta_deg]}
        self.collisions.append(hit)
        self._events.append(hit)

    def _on_separate(self, arbiter, space, data) -> None:
        other = arbiter.shapes[1]
        self._touching[other] = max(0, self._touching.get(other, 0) - 1)
        self._let_go[other] = self._t_sub

    # --- records ----------------------------------------------------------------
    def drain_events(self) -> list[dict]:
        """Events since the last call: collision, shot, launcher (each with 'kind' and 't')."""
        events, self._events = self._events, []
        return events

    def stats(self) -> dict:
        return {"shots": len(self.shots), "hits": sum(1 for s in self.shots if s["hit"]),
                "collisions": len(self.collisions)}
