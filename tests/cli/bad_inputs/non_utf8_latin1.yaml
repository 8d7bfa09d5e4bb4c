scene: cuboid
# température de référence
