scene: cuboid
temperature: {steps: 5000}
