# expect: 5:19 selector 'fallback' has no children (an empty composite)
root:
  sequence:
    children:
      - selector: {name: fallback, children: []}
