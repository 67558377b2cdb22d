# expect: MissingKey 3:1
bodies: [BODY a]
BODY a:
  name: a
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
