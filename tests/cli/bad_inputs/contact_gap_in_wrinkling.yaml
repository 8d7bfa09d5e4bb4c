scene: wrinkling
contact: {gap: 1 mm}
