# expect: 4:6 anchor '&x' is defined twice (first at line 3)
blackboard:
  a: &x 1
  b: &x 2
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
