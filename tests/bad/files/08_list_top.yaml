# expect: 1:1 the top level is a list, not a mapping (a mission, robot config, instructions, substitution rules, faults or field file is a YAML mapping)
- success
