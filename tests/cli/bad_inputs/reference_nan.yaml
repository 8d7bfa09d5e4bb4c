scene: cuboid
temperature: {reference: .nan}
