# expect: 2:1 field file: size_tiles, start_corner, obstacles go under a top-level 'field:' key (write 'field:' first and indent them)
size_tiles: [6, 6]
start_corner: 1
obstacles: []
