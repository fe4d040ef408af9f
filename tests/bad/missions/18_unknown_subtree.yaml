# expect: 7:18 unknown subtree 'aproach' (did you mean 'approach'?)
subtrees:
  approach: success
root:
  sequence:
    children:
      - subtree: aproach
