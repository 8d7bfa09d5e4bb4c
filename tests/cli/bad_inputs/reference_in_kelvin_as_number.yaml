scene: cuboid
temperature: {reference: 303.15}
