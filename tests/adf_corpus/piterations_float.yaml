# expect: WrongType 7:25
soft bodies: [BODY cloth]
BODY cloth:
  name: cloth
  mesh: cloth.obj
  mass: 1.0
  config: {piterations: 2.5}
