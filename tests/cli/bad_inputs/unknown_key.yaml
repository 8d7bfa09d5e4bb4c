scene: cuboid
lce: {youngs_modulus: 60 kPa}
