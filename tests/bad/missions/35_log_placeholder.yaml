# expect: 5:18 log: '{start_cornr}' in 'message' is blackboard key 'start_cornr', which is never set (did you mean 'start_corner'?)
blackboard:
  start_corner: 0
root:
  log: {message: "localized in corner {start_cornr}"}
