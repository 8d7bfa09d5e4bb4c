scene: cuboid
lce: {nu: -1}
