# expect: 2:1 unknown top-level key 'roots' (did you mean 'root'?)
roots:
  success
