# expect: 5:19 fault 'launcher_jam' starts at node 'fir', which the mission does not have (did you mean 'fire'?)
# mission: competition
faults:
  - kind: launcher_jam
    start: {node: fir}
