scene: cuboid
temperature: {steps: 2}
