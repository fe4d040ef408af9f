# expect: 3:3 unknown objective 'hit' (did you mean 'hits'?)
objectives:
  hit: {at_least: 1}
root: success
