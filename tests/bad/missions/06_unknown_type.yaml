# expect: 5:9 unknown node type 'wiat' (did you mean 'wait'?)
root:
  sequence:
    children:
      - wiat: {seconds: 1}
