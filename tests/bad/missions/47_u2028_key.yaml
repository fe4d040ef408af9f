# expect: 3:1 unknown top-level key 'ro\u2028ot'
blackboard: {x: 1}
"ro\u2028ot": 1
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
