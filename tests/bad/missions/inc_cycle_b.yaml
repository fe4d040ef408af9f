include: [20_include_cycle.yaml]
root: success
