scene: cuboid
lce:
  E: 60 kPa
  E: 70 kPa
