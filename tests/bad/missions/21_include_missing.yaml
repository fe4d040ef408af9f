# expect: 5:18 included file 'no_such_file.yaml' does not exist
root:
  sequence:
    children:
      - include: no_such_file.yaml
