# expect: 5:18 log: '{}' in 'message' names no blackboard key (write '{KEY}' with the key's name)
blackboard:
  balls: 3
root:
  log: {message: "{} balls left"}
