scene: microvalve
contact: {penalty: big}
