cuboid
