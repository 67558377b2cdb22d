# expect: InvalidValue 7:28
bodies: [BODY a]
BODY a:
  name: a
  mass: 1.0
  shape: box
  location: {position: {x: .nan, y: 0, z: 0}}
  geometry: {x: 0.1, y: 0.1, z: 0.1}
