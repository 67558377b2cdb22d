# expect: InvalidValue 8:35
bodies: [BODY a]
BODY a:
  name: a
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
  damping: {linear: 0.5, angular: 1.5}
