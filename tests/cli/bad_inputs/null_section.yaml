scene: cuboid
geometry: {size: null}
