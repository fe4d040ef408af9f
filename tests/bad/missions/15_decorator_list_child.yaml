# expect: 3:30 invert: 'child' is one node (wrap several in a sequence)
root:
  invert: {name: not, child: [success, failure]}
