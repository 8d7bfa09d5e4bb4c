scene: cuboid
mesh: {refinement: 1.5}
