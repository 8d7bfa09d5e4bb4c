scene: cuboid
lce: {director: [1, 0]}
