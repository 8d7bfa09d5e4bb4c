scene: bilayer
substrate: {ratio: 50}
