# expect: Syntax 9:1
bodies: [BODY a]
BODY a:
  name: a
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
  location: {position: {x: 1, y: 2, z: 3}
