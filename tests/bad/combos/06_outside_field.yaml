# expect: 8:33 go_to: 'target' [9.5, 4.58] is outside the 6 x 6 tile field ('field_size', from f06_small.yaml)
# args: --field f06_small.yaml
blackboard:
  field_size: [12, 12]
  launch_point: [9.5, 4.58]
root:
  sequence:
    children: [{go_to: {target: "${launch_point}"}}]
