# expect: 2:1 unknown top-level key 'modueles' (did you mean 'modules'?)
modueles:
  driver: {use: sim}
