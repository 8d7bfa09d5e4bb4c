scene: cuboid
study: {eigenvalues: 2}
