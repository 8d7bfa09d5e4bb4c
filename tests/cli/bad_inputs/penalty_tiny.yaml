scene: microvalve
contact: {penalty: 1}
