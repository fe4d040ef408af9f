# expect: 3:10 no_go must be a list of zones, got 'everywhere'
blackboard:
  no_go: everywhere
root:
  go_to: {target: [3, 3]}
