# A short run that fails: the second leg cannot be driven within its time
# limit. The monitor's tests use it for a failing trace (jump to failure).
mission: short_fail
description: "drive a short leg, then time out on a long one"
root:
  sequence:
    name: short fail
    children:
      - drive: {name: first leg, distance_cm: 20}
      - timeout:
          name: one second only
          seconds: 1.0
          child: {drive: {name: long leg, distance_cm: 200}}
      - rotate: {name: never turned, angle_deg: 90}
