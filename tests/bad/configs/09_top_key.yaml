# expect: 2:1 unknown top-level key 'module' (did you mean 'modules'?)
module:
  driver: {use: sim}
modules:
  driver: {use: sim}
