scene: cuboid
lce: {nu: 0.7}
