scene: wrinkling
substrate: {ratio: 0.5}
