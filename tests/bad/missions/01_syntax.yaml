# expect: 4:4 YAML syntax: expected
root:
  sequence: {children: [success
bad: 1
