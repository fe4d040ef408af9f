# expect: 5:1 unknown top-level key 'parameters' (known: mission, description, blackboard, include, subtrees, root, objectives, time_limit_s, on_timeout)
blackboard:
  balls: 3
root: success
parameters:
  balls: 2
