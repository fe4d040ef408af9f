# expect: inc_cycle_b.yaml:1:11 include cycle: 20_include_cycle.yaml → inc_cycle_b.yaml → 20_include_cycle.yaml
include: [inc_cycle_b.yaml]
root: success
