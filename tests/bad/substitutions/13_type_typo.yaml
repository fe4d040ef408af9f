# expect: 4:5 rule 1 (type: localise) matches no node of mission 'competition' (did you mean 'localize'?)
# mission: competition
substitutions:
  - type: localise
    with: {test: {}}
