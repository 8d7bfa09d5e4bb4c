scene: cuboid
contact: {enabled: true, gap: 0.35 mm}
