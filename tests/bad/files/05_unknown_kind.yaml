# expect: 2:1 cannot tell what kind of file this is: no top-level key of a mission (root), a robot config (modules), instructions (parameters, items), substitution rules (substitutions), faults (faults) or a field (field); give --kind
colour: red
wheels: 2
