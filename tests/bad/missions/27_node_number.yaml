# expect: 5:9 a node is a type name or a mapping
root:
  sequence:
    children:
      - 42
