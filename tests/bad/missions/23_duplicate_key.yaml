# expect: 4:3 YAML syntax
root:
  wait: {seconds: 1}
  wait: {seconds: 2}
