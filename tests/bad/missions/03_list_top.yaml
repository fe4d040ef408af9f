# expect: 1:1 a mission file is a mapping
# args: --kind mission
- success
