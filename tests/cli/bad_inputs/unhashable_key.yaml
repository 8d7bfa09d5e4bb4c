scene: cuboid
? [1, 2]
: 3
