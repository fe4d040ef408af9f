# expect: 3:19 wait: 'seconds' must be a number, got 'soon'
root:
  wait: {seconds: soon}
