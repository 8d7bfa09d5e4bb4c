scene: cuboid
temperature: {reference: -300}
