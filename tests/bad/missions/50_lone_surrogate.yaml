# expect: 2:10 string contains a lone surrogate (\ud800), which is not text
mission: "a\ud800"
root:
  sequence:
    children:
      - wait: {seconds: 0.1}
