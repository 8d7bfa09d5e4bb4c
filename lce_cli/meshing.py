"""How many elements each built-in scene's mesh has: pure functions of the case.

The scenes build their meshes from these counts, and the resource estimate
(:mod:`lce_cli.config.resources`) refuses a case whose mesh cannot fit before anything is
built; both read the same functions here, so the estimate cannot drift from the mesh (and
the configuration stage needs no scene module).
"""

from __future__ import annotations

import math

# wrinkling cell: elements per wavelength along the film, through the film, through the
# substrate, and the height of the substrate element under the film in film thicknesses
ELEMENTS_PER_WAVELENGTH = 16
FILM_ELEMENTS = 1
SUBSTRATE_ELEMENTS = 10
FIRST_SUBSTRATE_ELEMENT = 2.0


def microvalve_divisions(case) -> dict[str, int]:
    """Elements along the half length, the full width and the half height."""
    k = case.mesh.refinement
    return {"x": 8 * k, "y": 2 * k, "z": 2 * k}


def wrinkling_divisions(case) -> dict[str, float]:
    k = case.mesh.refinement
    return {"x": ELEMENTS_PER_WAVELENGTH * k, "film": FILM_ELEMENTS * k,
            "substrate": SUBSTRATE_ELEMENTS * k, "first": FIRST_SUBSTRATE_ELEMENT / k}


def bilayer_plate_size(case) -> tuple[float, float]:
    """(length along the director, width across it) in m."""
    g = case.geometry
    width = g.length / g.aspect_ratio if g.aspect_ratio else g.width
    return float(g.length), float(width)


def bilayer_divisions(case) -> dict[str, int]:
    length, width = bilayer_plate_size(case)
    m = case.mesh
    size = m.element_size / m.refinement
    return {"x": max(m.min_elements, math.ceil(0.5 * length / size - 1e-9)),
            "y": max(m.min_elements, math.ceil(0.5 * width / size - 1e-9)),
            "z": m.thickness_elements * m.refinement,
            "film": case.film.layers if case.film.model == "resolved" else 0}
