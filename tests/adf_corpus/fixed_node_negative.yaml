# expect: InvalidValue 9:7
soft bodies: [BODY cloth]
BODY cloth:
  name: cloth
  mesh: cloth.obj
  mass: 1.0
  config:
    fixed nodes:
    - -4
