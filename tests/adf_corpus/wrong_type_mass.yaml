# expect: WrongType 5:9
bodies: [BODY a]
BODY a:
  name: a
  mass: heavy
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
