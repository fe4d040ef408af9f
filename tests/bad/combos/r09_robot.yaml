robot: small
modules:
  driver: {use: sim}
