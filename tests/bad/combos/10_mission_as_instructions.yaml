# expect: 10_mission_as_instructions.yaml:1:1 this is a mission file, not an instructions file (given as --instructions)
# args: --instructions 10_mission_as_instructions.yaml
root: success
