# expect: WrongType 2:9
bodies: BODY a
BODY a:
  name: a
  mass: 0
