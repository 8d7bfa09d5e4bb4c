scene: cuboid
lce: {director: [0, 0, 0]}
