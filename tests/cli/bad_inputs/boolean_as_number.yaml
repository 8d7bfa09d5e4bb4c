scene: cuboid
lce: {E: true}
