# expect: i03_type.yaml:2:12 'pause_s' must be a number, got 'fast'
# args: --instructions i03_type.yaml
blackboard:
  pause_s: 0.5
root:
  wait: {seconds: "${pause_s}"}
