scene: cuboid
lce: {E: 3 mm}
