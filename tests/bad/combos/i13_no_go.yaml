parameters:
  no_go:
    - polygon: [[0, 0], [10, 10], [20, 20]]
