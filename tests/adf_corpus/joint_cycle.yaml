# expect: JointCycle 38:10
bodies: [BODY a, BODY b, BODY c]
joints: [JOINT a-b, JOINT b-c, JOINT c-a]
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
BODY c:
  name: c
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
JOINT a-b:
  name: a-b
  parent: BODY a
  child: BODY b
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
JOINT b-c:
  name: b-c
  parent: BODY b
  child: BODY c
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
JOINT c-a:
  name: c-a
  parent: BODY c
  child: BODY a
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
