scene: cuboid
lce: {beta: -0.5}
