parameters:
  pause_s: 0.2
  pause_sec: 0.5
