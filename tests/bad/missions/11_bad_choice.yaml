# expect: 3:22 parallel: 'policy' must be one of all, one, selected; got 'any'
root:
  parallel: {policy: any, children: [success, running]}
