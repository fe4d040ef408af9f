# expect: 3:10 wait: unknown parameter 'secnds' (did you mean 'seconds'?)
root:
  wait: {secnds: 2, seconds: 1}
