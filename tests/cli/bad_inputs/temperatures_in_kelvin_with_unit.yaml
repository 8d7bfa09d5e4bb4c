scene: cuboid
temperature: {reference: 303.15 K, final: 353.65 K, steps: 2}
