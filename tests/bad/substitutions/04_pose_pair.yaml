# expect: 4:25 'pose' is [x_cm, y_cm, theta_deg] or truth, got [1, 2]
substitutions:
  - name: fire
    with: {test: {pose: [1, 2]}}
