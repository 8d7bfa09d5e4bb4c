scene: microvalve
geometry: {width: 5 mm}
