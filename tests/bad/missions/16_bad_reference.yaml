# expect: 5:19 'seconds' refers to blackboard key 'pause_s', which is never set (did you mean 'pause'?)
blackboard:
  pause: 2.0
root:
  wait: {seconds: "${pause_s}"}
