# expect: InvalidValue 6:28
soft bodies: [BODY Cheese]
BODY Cheese:
  name: Cheese
  mesh: Cheese.STL
  config: {kLST: 0.5, kDF: -1.0}
  mass: 1.0
