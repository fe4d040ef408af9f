# expect: 3:6 YAML tags are not supported ('!!bool')
blackboard:
  x: !!bool 1.0
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
