# expect: 3:10 alias '*a' refers to the list or mapping it is inside (a recursive structure)
blackboard:
  a: &a [*a]
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
