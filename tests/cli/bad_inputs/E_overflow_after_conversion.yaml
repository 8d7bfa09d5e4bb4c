scene: cuboid
lce: {E: 1e300 GPa}
