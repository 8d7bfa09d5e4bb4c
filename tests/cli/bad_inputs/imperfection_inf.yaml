scene: microvalve
analysis: {imperfection: .inf}
