# expect: MissingMesh 6:9
bodies: [BODY a]
low resolution path: ./no_such_dir/
BODY a:
  name: a
  mesh: Nothing.STL
  mass: 1.0
