# expect: f06_small.yaml:1:1 this is a field file, not a robot config (given as --robot)
# args: --robot f06_small.yaml
root: success
