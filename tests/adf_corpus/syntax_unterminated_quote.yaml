# expect: Syntax 4:9
bodies: [BODY a]
BODY a:
  name: "a
  mass: 1.0
