scene: cuboid
lce: {E: 1e400}
