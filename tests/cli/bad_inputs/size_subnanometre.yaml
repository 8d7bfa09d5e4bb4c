scene: cuboid
geometry: {size: 1e-12}
