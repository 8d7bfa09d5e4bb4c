scene: cuboid
geometry: {size: 0}
