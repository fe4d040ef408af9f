# expect: i02_unknown.yaml:3:3 the mission 'p02' has no parameter 'pause_sec' (did you mean 'pause_s'?)
# args: --instructions i02_unknown.yaml
mission: p02
blackboard:
  pause_s: 0.5
root:
  wait: {seconds: "${pause_s}"}
