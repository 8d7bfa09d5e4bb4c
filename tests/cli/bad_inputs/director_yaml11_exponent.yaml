scene: cuboid
lce: {director: [1e-3, 0, 1]}
temperature: {steps: 2}
