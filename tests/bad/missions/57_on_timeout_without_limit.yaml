# expect: 2:1 'on_timeout' needs 'time_limit_s' (the time limit it follows)
on_timeout: stop
root: success
