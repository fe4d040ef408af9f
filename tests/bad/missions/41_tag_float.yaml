# expect: 3:6 YAML tags are not supported ('!!float')
blackboard:
  x: !!float abc
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
