scene: cuboid
geometry: {size: -1 mm}
