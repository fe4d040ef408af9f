items:
  - waypoint: [3, 4]
  - fire: 1
  - waypoint: [13, 2]
