# expect: 4:5 unknown key 'wiht' in a rule (did you mean 'with'?) (known: name, glob, type, with)
substitutions:
  - name: fire
    wiht: {test: {}}
