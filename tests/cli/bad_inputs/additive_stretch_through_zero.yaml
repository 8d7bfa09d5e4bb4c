scene: cuboid
lce: {convention: additive, beta: 5}
