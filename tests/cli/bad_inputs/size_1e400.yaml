scene: cuboid
geometry: {size: 1e400}
