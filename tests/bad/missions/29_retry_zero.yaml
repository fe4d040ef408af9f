# expect: 3:18 retry: 'count' must be ≥ 1, got 0
root:
  retry: {count: 0, child: failure}
