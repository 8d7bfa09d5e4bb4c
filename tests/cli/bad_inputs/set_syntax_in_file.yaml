scene: cuboid
lce.E: 60 kPa
