scene: bilayer
mesh: {element_size: 1 nm}
