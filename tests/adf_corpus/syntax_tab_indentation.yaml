# expect: Syntax 4
bodies: [BODY a]
BODY a:
	name: a
