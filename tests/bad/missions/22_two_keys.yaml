# expect: 5:9 a node is a mapping with exactly one key, its type; got wait, success
root:
  sequence:
    children:
      - wait: {seconds: 1}
        success: {}
