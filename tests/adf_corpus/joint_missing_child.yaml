# expect: MissingKey 14:1
bodies: [BODY a, BODY b]
joints: [JOINT a-b]
BODY a:
  name: a
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
BODY b:
  name: b
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
JOINT a-b:
  name: a-b
  parent: BODY a
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
