# expect: 4:5 rule 1 (name: localise) matches no node of mission 'competition' (did you mean 'localize'?)
# mission: competition
substitutions:
  - name: localise
    with: {test: {}}
