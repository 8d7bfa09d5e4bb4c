scene: cuboid
lce: {T_NI: .inf}
