# expect: 3:1 unknown top-level key 'root' (did you mean 'robot'?)
# args: --kind robot
root: success
