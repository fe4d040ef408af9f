# expect: 5:22 sequence: 'memory' cannot be a blackboard reference
blackboard:
  m: true
root:
  sequence: {memory: "${m}", children: [success]}
