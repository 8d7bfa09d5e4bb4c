scene: bilayer
model: plane_strain
