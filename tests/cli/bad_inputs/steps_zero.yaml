scene: cuboid
temperature: {steps: 0}
