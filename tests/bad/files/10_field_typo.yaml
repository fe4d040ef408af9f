# expect: 2:1 field file: unknown parameter 'feild' (did you mean 'field'?)
feild:
  size_tiles: [6, 6]
