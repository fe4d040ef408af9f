# expect: 3:5 a rule matches by exactly one of name, glob, type; got glob, type
substitutions:
  - glob: "to *"
    type: fire
    with: {test: {}}
