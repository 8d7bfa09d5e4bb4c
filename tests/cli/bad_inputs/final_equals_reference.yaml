scene: cuboid
temperature: {reference: 30, final: 303.15 K}
