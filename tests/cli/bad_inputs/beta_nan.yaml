scene: cuboid
lce: {beta: .nan}
