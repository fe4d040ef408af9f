# expect: 5:27 check: 'op' must be one of ==, !=, <, <=, >, >=, in, not_in, exists; got '=' (did you mean '=='?)
blackboard:
  balls: 3
root:
  check: {key: balls, op: "=", value: 3}
