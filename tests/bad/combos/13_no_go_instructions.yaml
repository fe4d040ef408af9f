# expect: i13_no_go.yaml:3:5 no_go[0].polygon has no area (its vertices are on one line)
# args: --instructions i13_no_go.yaml
blackboard:
  no_go: []
root:
  go_to: {target: [3, 3]}
