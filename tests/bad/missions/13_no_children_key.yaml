# expect: 3:13 sequence 'sequence' has no children
root:
  sequence: {memory: true}
