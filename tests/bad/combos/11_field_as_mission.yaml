# expect: 11_field_as_mission.yaml:1:1 this is a field file, not a mission file (given as the mission)
# args: --field f06_small.yaml
field:
  size_tiles: [6, 6]
