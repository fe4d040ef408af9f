# expect: 4:45 test: 'after_s' must be ≥ 0.0 s, got -1.0
substitutions:
  - name: fire
    with: {test: {result: SUCCESS, after_s: -1}}
