scene: cuboid
lce: 5
