scene: cuboid
lce: {alpha: .inf}
