scene: cuboid
film: {thickness: 400 nm}
