scene: cuboid
lce: {alpha: 0}
