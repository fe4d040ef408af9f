# expect: 3:12 timeout 'timeout' needs a 'child' node
root:
  timeout: {seconds: 3}
