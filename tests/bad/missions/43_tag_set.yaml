# expect: 3:6 YAML tags are not supported ('!!set')
blackboard:
  x: !!set x
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
