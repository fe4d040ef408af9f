# expect: 1:1 the mission has no 'root' node
mission: nothing
blackboard: {a: 1}
