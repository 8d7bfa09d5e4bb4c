scene: cuboid
lce: {T_NI: 20}
