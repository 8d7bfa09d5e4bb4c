scene: cuboid
lce: {director: [x, y, z]}
