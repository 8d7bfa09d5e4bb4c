scene: cuboid
geometry: {size: 60 kPa}
