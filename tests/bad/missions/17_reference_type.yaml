# expect: 5:19 'seconds' refers to 'pause' whose initial value does not fit: 'seconds' must be a number, got a list (the value: line 3:10)
blackboard:
  pause: [1, 2, 3]
root:
  wait: {seconds: "${pause}"}
