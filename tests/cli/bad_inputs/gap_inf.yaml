scene: microvalve
contact: {gap: .inf}
