# expect: 02_parameter_unknown.yaml:1:1 this is a mission file, not a field file (given as --field)
# args: --field 02_parameter_unknown.yaml
root: success
