scene: cuboid
temperature: {final: 80 m}
