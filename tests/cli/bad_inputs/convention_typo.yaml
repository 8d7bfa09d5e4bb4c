scene: cuboid
lce: {convention: multiplicativ}
