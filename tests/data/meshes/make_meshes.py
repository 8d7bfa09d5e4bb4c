"""Regenerate the .msh fixtures of this folder from their .geo scripts (and the data fixture).

    .venv/bin/python tests/data/meshes/make_meshes.py

Each .msh is what `gmsh -N file.geo -o file.msh` writes (MSH 4.1); box_fields.vtu is a
tetrahedral box without physical groups carrying a director per cell and a temperature per node.
"""

from __future__ import annotations

from pathlib import Path

import gmsh
import meshio
import numpy as np

HERE = Path(__file__).resolve().parent
GEO = ["two_layer_tet", "box_hex", "plate_tri", "plate_quad", "valve"]


def mesh_geo(name: str) -> None:
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(HERE / f"{name}.geo"))
        dimension = max(dim for dim, _ in gmsh.model.getPhysicalGroups())
        gmsh.model.mesh.generate(dimension)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.write(str(HERE / f"{name}.msh"))
    finally:
        gmsh.finalize()


def fields_mesh() -> None:
    """box [0, 2] x [0, 1] x [0, 0.5] (mm) of tetrahedra, no groups; cell data 'director'
    (x at the bottom half, z above), point data 'T' = 30 + 100 z (degC: 30 to 80)."""
    mesh = meshio.read(HERE / "two_layer_tet.msh")
    tetra = mesh.cells_dict["tetra"]
    points = mesh.points
    centroid_z = points[tetra, 2].mean(axis=1)
    director = np.where(centroid_z[:, None] < 0.25, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    meshio.write(HERE / "box_fields.vtu", meshio.Mesh(
        points, [("tetra", tetra)], cell_data={"director": [director]},
        point_data={"T": 30.0 + 100.0 * points[:, 2]}))


if __name__ == "__main__":
    for geo in GEO:
        mesh_geo(geo)
    fields_mesh()
