scene: bilayer
clamp: full
