# expect: 5:19 'seconds' refers to 'pause' whose initial value does not fit
blackboard:
  pause: [1, 2, 3]
root:
  wait: {seconds: "${pause}"}
