scene: microvalve
temperature: {final: 60}
