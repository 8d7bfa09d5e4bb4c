scene: cuboid
analysis: {rtol: .nan}
