parameters:
  pause_s: fast
