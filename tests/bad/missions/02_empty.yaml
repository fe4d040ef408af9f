# expect: 1:1 a mission file is a mapping with a 'root' node (the file is empty)
# args: --kind mission
