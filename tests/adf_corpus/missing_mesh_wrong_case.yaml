# expect: MissingMesh 7:9
# Cyl02.STL exists in that directory; Linux file names are case-sensitive, as in AMBF.
bodies: [BODY cyl]
low resolution path: ../../../shared/ambf-reference/thesis/meshes/blender_afmb/shapes/low_res/
BODY cyl:
  name: cyl
  mesh: cyl02.stl
  mass: 0.0
