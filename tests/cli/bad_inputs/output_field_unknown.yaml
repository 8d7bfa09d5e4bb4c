scene: cuboid
output: {fields: [displacement, strain]}
