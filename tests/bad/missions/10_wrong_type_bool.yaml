# expect: 3:22 sequence: 'memory' must be true or false, got 'yes'
root:
  sequence: {memory: "yes", children: [success]}
