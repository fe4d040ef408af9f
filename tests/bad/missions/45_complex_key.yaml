# expect: 3:5 a mapping key must be a plain value, not a list
blackboard:
  ? [a, b]
  : 1
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
