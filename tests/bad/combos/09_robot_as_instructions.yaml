# expect: r09_robot.yaml:1:1 this is a robot config, not an instructions file (given as --instructions)
# args: --instructions r09_robot.yaml
root: success
