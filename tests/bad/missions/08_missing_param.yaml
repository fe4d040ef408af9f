# expect: 5:15 wait: missing required parameter 'seconds'
root:
  sequence:
    children:
      - wait: {name: pause}
