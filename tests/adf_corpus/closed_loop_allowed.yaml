# expect: Ok
bodies: [BODY base, BODY left, BODY right, BODY top]
joints: [JOINT base-left, JOINT base-right, JOINT left-top, JOINT right-top]
BODY base:
  name: base
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
BODY left:
  name: left
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
BODY right:
  name: right
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
BODY top:
  name: top
  mass: 1.0
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
JOINT base-left:
  name: base-left
  parent: BODY base
  child: BODY left
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
JOINT base-right:
  name: base-right
  parent: BODY base
  child: BODY right
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
JOINT left-top:
  name: left-top
  parent: BODY left
  child: BODY top
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
JOINT right-top:
  name: right-top
  parent: BODY right
  child: BODY top
  parent pivot: {x: 0, y: 0, z: 0}
  parent axis: {x: 0, y: 0, z: 1}
  child pivot: {x: 0, y: 0, z: 0}
  child axis: {x: 0, y: 0, z: 1}
  redundant: true
