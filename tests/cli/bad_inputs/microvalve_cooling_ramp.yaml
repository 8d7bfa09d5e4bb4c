scene: microvalve
temperature: {final: 40}
