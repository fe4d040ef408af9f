# expect: 5:25 wait: 'seconds' must be a finite number, got nan
root:
  sequence:
    children:
      - wait: {seconds: .nan}
