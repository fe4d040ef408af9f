# expect: 2:15 'time_limit_s' must be more than 0 s
time_limit_s: 0
root: success
