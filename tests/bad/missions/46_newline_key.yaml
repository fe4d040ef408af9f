# expect: 3:1 unknown top-level key 'ro\not'
blackboard: {x: 1}
"ro\not": 1
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
