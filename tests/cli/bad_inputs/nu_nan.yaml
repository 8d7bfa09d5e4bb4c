scene: cuboid
lce: {nu: .nan}
