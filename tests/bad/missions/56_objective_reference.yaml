# expect: 5:15 'at_least' refers to blackboard key 'ball', which is never set (did you mean 'balls'?)
blackboard: {balls: 3}
objectives:
  hits:
    at_least: "${ball}"
root: success
