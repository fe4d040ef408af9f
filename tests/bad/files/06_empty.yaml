# expect: 1:1 the file is empty (a mission, robot config, instructions, substitution rules, faults or field file is a YAML mapping)
