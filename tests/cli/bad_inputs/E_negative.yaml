scene: cuboid
lce: {E: -5 kPa}
