# expect: Encoding 4:12
bodies: [BODY a]
BODY a:
  name: café
  mass: 0
