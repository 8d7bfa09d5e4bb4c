scene: cuboid
lce: {director: [.nan, 0, 1]}
