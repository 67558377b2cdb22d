# expect: DuplicateName 2:18
bodies: [BODY a, BODY a]
BODY a:
  name: a
  mass: 0
