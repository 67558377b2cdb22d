# expect: Ok		(trailing tabs and tabs in comments, as in the PSM files)
bodies: [BODY a]			
BODY a:
  name: a	# the	name
  mass: 1.0		
  shape: box
  geometry: {x: 0.1, y: 0.1, z: 0.1}
