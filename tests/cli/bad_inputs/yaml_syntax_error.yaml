scene: [cuboid
lce: {E: 1}
