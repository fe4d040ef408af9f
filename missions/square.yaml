mission: square
description: >
  Drive a square of side `side_cm`, turning clockwise at each corner: the
  simplest mission, runnable before any navigation plugin exists.
blackboard:
  side_cm: 90.0
  turn_deg: 90.0
subtrees:
  side:
    sequence:
      children:
        - drive: {distance_cm: "${side_cm}"}
        - rotate: {angle_deg: "${turn_deg}"}
root:
  sequence:
    name: Square
    children:
      - repeat:
          name: Four sides
          count: 4
          child: {subtree: side}
      - stop
