# expect: 4:27 test: 'result' must be one of SUCCESS, FAILURE, RUNNING; got 'SUCCES' (did you mean 'SUCCESS'?)
substitutions:
  - name: localize
    with: {test: {result: SUCCES}}
