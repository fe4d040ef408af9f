# expect: 6:36 subtree cycle: a → b → a
subtrees:
  a:
    sequence: {children: [subtree: b]}
  b:
    sequence: {children: [subtree: a]}
root:
  subtree: a
