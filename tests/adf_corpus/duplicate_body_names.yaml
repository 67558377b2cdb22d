# expect: DuplicateName 10:1
bodies: [BODY a, BODY b]
BODY a:
  name: link
  mass: 1.0
  shape: sphere
  geometry: {radius: 0.1}
# AMBF strips spaces from names, so `li nk` and `link` are the same ROS name.
# A second body with the same name in the same namespace:
BODY b:
  name: li nk
  mass: 1.0
  shape: sphere
  geometry: {radius: 0.1}
