# expect: WrongType 7:13
bodies: [BODY a]
BODY a:
  name: a
  mass: 1.0
  shape: box
  location: [1, 2, 3]
  geometry: {x: 0.1, y: 0.1, z: 0.1}
