# expect: WrongType 2:1
- bodies
- joints
