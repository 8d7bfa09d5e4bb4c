"""The cuboid at every size: Newton's tolerances are relative to the problem's own forces.

Why: the residual is a force (N), so an absolute floor (atol = 1e-12 N) that is negligible for
a 1 mm cube accepted a 1 µm cube's residual at 1e-4 of its load (stress 0.8 Pa, stretch error
3e-5). The expected stretches are eq. 1 and the eigen-stretch written out here; the stress is
compared with E, the only stress scale of a free, stress-free block. 10 nm also checks that the
symmetry planes are found relative to the block's size (an absolute 1e-8 m tolerance put every
node of a 10 nm cube on them: stretch error 0.31).
"""

from __future__ import annotations

import pytest

from lce_cli import run_case

T_REF, T_FINAL, ALPHA, BETA, T_NI, E = 30.0, 80.5, 0.26, 0.5, 80.5, 60e3


def _eq1(T: float) -> float:
    return 1.0 + BETA * max(1.0 - T / T_NI, 0.0) ** ALPHA


@pytest.mark.parametrize("size", [1e-8, 1e-7, 1e-6, 1e-3, 1.0])
def test_cuboid_stretches_and_stress_do_not_depend_on_its_size(tmp_path, size):
    summary = run_case({"scene": "cuboid", "geometry": {"size": size},
                        "temperature": {"reference": T_REF, "final": T_FINAL, "steps": 5},
                        "lce": {"director": [0, 0, 1], "E": E},
                        "output": {"plots": False, "xdmf": False, "fields": []}},
                       out=tmp_path / "run")
    rho = _eq1(T_FINAL) / _eq1(T_REF)
    quantities = summary["quantities"]
    assert summary["status"] == "ok"
    assert quantities["stretch_z"] == pytest.approx(rho, abs=1e-9)
    assert quantities["stretch_x"] == pytest.approx(rho**-0.5, abs=1e-9)
    assert quantities["stretch_y"] == pytest.approx(rho**-0.5, abs=1e-9)
    assert quantities["max_stress"] / E <= 1e-9
