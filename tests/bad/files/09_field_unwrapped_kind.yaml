# expect: 3:1 field file: size_tiles go under a top-level 'field:' key (write 'field:' first and indent them)
# args: --kind field
size_tiles: [6, 6]
description: "a small field"
