# expect: 5:16 guard: 'key' is blackboard key 'armed', which is never set
blackboard:
  ready: true
root:
  guard: {key: armed, op: "==", value: true, child: success}
