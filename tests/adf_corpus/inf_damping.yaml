# expect: InvalidValue 7:21
bodies: [BODY a]
BODY a:
  name: a
  mass: 1.0
  shape: box
  damping: {linear: -.inf, angular: 0.1}
  geometry: {x: 0.1, y: 0.1, z: 0.1}
