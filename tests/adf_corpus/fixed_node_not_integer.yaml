# expect: WrongType 7:29
soft bodies: [BODY cloth]
BODY cloth:
  name: cloth
  mesh: cloth.obj
  mass: 1.0
  config: {fixed nodes: [0, 1.5, 3]}
