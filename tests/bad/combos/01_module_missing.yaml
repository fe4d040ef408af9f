# expect: 6:9 go_to needs modules the robot config 'sim-minimal' lacks: navigator, obstacle_avoider, pathfinder, pilot
# args: --robot ../../robots/sim-minimal.yaml
root:
  sequence:
    children:
      - go_to: {target: [3, 3]}
