scene: microvalve
mesh: {refinement: 1000}
