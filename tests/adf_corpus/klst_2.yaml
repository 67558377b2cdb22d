# expect: InvalidValue 8:11
soft bodies: [BODY Cheese]
BODY Cheese:
  name: Cheese
  mesh: Cheese.STL
  mass: 10.0
  config: {
    kLST: 2,
    kDP: 0.001,
  }
