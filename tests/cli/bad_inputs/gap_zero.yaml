scene: microvalve
contact: {gap: 0}
