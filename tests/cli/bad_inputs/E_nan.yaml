scene: cuboid
lce: {E: .nan}
