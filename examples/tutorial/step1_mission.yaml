# Tutorial step 1: the countdown's start comes from the blackboard, and its
# output goes to the key `left` (remapped from its default `remaining`).
mission: countdown
blackboard:
  from: 4
root:
  sequence:
    children:
      - countdown: {start: "${from}", remaining: left}
      - check: {key: left, op: "==", value: 0}
