# expect: 6:5 rule 2 (name: fire) matches only nodes rule 1 already replaces
# mission: competition
substitutions:
  - type: fire
    with: {test: {}}
  - name: fire
    with: {test: {}}
