# expect: Syntax 5:8
bodies: [BODY a]
BODY a:
  name: a
   mass: 1.0
