scene: cuboid
temperature: {final: 353.15}
