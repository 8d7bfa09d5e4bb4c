scene: cuboid
geometry: {size: .nan}
