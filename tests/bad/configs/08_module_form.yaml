# expect: 4:13 odometer: give the implementation as 'odometer: {use: NAME, ...settings}'
modules:
  driver: {use: sim}
  odometer: [midpoint]
