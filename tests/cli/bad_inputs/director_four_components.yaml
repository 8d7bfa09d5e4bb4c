scene: cuboid
lce: {director: [1, 0, 0, 0]}
