# expect: 3:6 YAML tags are not supported ('!!int'): write the value without a tag
blackboard:
  x: !!int 3.5
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
