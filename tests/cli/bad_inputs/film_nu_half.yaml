scene: wrinkling
film: {nu: 0.5}
