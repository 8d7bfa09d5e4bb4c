scene: cuboid
mesh: {refinement: two}
