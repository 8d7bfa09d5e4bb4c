scene: bilayer
film: {thickness: 1 mm}
