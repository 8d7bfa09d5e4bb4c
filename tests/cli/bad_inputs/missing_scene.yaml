lce: {E: 60 kPa}
