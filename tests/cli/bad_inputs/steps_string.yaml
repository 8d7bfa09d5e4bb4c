scene: cuboid
temperature: {steps: many}
