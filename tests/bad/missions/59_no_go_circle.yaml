# expect: 4:5 no_go[1].circle needs exactly 'center' and 'radius_cm', got {'center': [120, 50]}
blackboard:
  no_go:
    - {polygon: [[10, 10], [40, 10], [40, 40]]}
    - {circle: {center: [120, 50]}}
root:
  go_to: {target: [3, 3]}
