# expect: 4:11 'with' is 'test: {result, after_s, set, pose, corner, message}' or 'node: {TYPE: {parameters}}'
substitutions:
  - name: fire
    with: {stub: {}}
