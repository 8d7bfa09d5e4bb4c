scene: cuboid
geometry: {size: 3 zorks}
