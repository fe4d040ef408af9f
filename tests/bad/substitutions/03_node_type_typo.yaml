# expect: 4:19 unknown node type 'lg' (did you mean 'log'?)
substitutions:
  - type: fire
    with: {node: {lg: {message: x}}}
