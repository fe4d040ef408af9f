# expect: 4:5 the test's 'corner' refers to blackboard key 'cornr', which mission 'competition' never sets
# mission: competition
substitutions:
  - name: localize
    with: {test: {pose: truth, corner: "${cornr}"}}
