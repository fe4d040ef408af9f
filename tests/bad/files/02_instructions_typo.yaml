# expect: 2:1 unknown top-level key 'paramters' (did you mean 'parameters'?) (known: parameters, items)
paramters:
  start_corner: 1
