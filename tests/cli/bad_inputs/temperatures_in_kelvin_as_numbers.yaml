scene: cuboid
temperature: {reference: 303.15, final: 353.65}
