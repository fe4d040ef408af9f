# expect: 5:35 'target' refers to blackboard key 'nowhere', which is never set
# mission: competition
substitutions:
  - type: fire
    with: {node: {go_to: {target: "${nowhere}"}}}
