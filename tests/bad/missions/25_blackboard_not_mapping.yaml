# expect: 2:13 'blackboard' is a mapping of key: initial value
blackboard: [a, b]
root: success
