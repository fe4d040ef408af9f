# expect: 1:1 a mission file is a mapping
- success
