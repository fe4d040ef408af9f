# expect: 2:16 'substitutions' is a list of rules: - {name|glob|type: ..., with: ...}
substitutions: []
