# A real LEGO EV3 run from a computer: the executive here, brick_agent.py on a
# stock ev3dev brick (plugins/ev3/README.md: copy it, start it, then
#   istallion run missions/competition.yaml --robot missions/robots/ev3.yaml
# ). The modules are those of missions/robots/sim.yaml; only the driver
# differs. Rehearse it in simulation through the same driver and agent:
#   istallion sim missions/localize.yaml --robot missions/robots/ev3.yaml --fake-sysfs
robot: ev3
description: "LEGO EV3 through brick_agent.py (stock ev3dev): ultrasonic + two colour sensors, midpoint odometry"
geometry:                     # what the software believes (nominal); measure your robot
  wheel_diameter_cm: 5.6
  wheelbase_cm: 15.0
  ultrasonic_offset_cm: 8.0   # ahead of the axle
  colour_behind_cm: 5.0       # behind the axle
  colour_separation_cm: 12.0  # between the two colour sensors
control:
  period_s: 0.02              # 50 Hz control cycle = one round trip to the agent
  tick_hz: 25                 # the behaviour tree ticks every other cycle
modules:
  driver:
    use: ev3
    connection: agent         # the executive on this computer, ev3dev2 on the brick
    agent_host: ev3dev.local  # the brick's name or IP address (or --set driver.agent_host=192.168.1.23)
    agent_port: 8765          # brick_agent.py --port
    connect_timeout_s: 5      # how long start-up waits for the agent
    reply_timeout_s: 1.0      # a cycle without a reply for this long stops the mission
    stop_action: brake        # how a motor stops at speed 0 and on stop_all
    left_motor: outA          # large motor, left wheel
    right_motor: outD         # large motor, right wheel
    m1: outB                  # medium motor, launcher load (ccw) / fire (cw)
    m2: outC                  # medium motor, launcher cock
    ultrasonic: in1           # front ultrasonic sensor
    colour_left: in2          # left colour sensor, behind the axle
    colour_right: in3         # right colour sensor, behind the axle
    reversed_motors: []       # motors mounted so that positive speed turns them backwards
  odometer: {use: midpoint}
  # median over a moving window: robust to the 1/3 of readings at 255 cm
  ultrasonic_filter: {use: median, mode: moving, size: 5}
  # mean over a short moving window: little delay, and line times are taken at
  # the level midway between line_below and floor_above (floor ≈ 50, line ≈ 15)
  colour_filter: {use: mean, mode: moving, size: 3, line_below: 27, floor_above: 38}
  ultrasonic_localizer: {use: wall_edges, turn_rate_dps: 60, wall_threshold_cm: 45}
  light_localizer: {use: crossing, turn_rate_dps: 40}
  # corrects heading and position at gridlines while driving along an axis
  odometry_corrector: {use: two_sensor, enabled: true}
  # navigation and the crossbow, as in sim.yaml
  navigator: {use: heading_hold, cruise_dps: 300}
  pathfinder: {use: segmented, order: xy}
  pilot: {use: watchful}
  obstacle_avoider: {use: astar}
  ball_launcher: {use: crossbow}
