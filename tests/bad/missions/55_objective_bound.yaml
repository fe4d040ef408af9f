# expect: 3:26 objective 'back_home': 'within_cm' must be a number, got 'near'
objectives:
  back_home: {within_cm: near}
root: success
