# expect: MissingKey 2:18
bodies: [BODY a, BODY b]
BODY a:
  name: a
  mass: 0
