# expect: JointCycle 12:10
bodies: [BODY a]
joints: [JOINT a-a]
BODY a:
  name: a
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
JOINT a-a:
  name: a-a
  parent: BODY a
  child: BODY a
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
