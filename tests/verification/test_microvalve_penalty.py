"""The penalty wall converges: as the penalty grows, the penetration at the penalty points
falls as 1/penalty and the deflection and contact pressure of the microvalve settle (plane
stress, coarse mesh).  Between penalty points the surface may penetrate slightly more; that
geometric penetration (`max_penetration`) tends to a small finite value (here ~6e-8 m, 2e-4
of the gap) rather than zero, which the test also bounds."""

import numpy as np

from lce_cli import run_case


def test_deflection_and_pressure_converge_with_penalty(tmp_path):
    penalties = [2.5e9, 2.5e10, 2.5e11]  # N/m^3; 'auto' is 100 E/h = 2.5e10 here
    runs = []
    for penalty in penalties:
        summary = run_case("cases/microvalve.yaml", out=tmp_path / f"p{penalty:g}", overrides=[
            "model=plane_stress", f"contact.penalty={penalty}", "temperature.final=76",
            "output.plots=false", "mesh.refinement=1", "output.xdmf=false"])
        runs.append(summary["quantities"])
    penetration = np.array([q["max_penetration_at_penalty_points"] for q in runs])
    assert all(q["max_penetration"] < 1e-3 * 0.35e-3 for q in runs[1:])
    deflection = np.array([q["max_deflection"] for q in runs])
    pressure = np.array([q["max_contact_pressure"] for q in runs])
    slope = np.polyfit(np.log(penalties), np.log(penetration), 1)[0]
    assert abs(slope + 1) < 0.1, slope  # penetration ~ 1/penalty
    # successive changes shrink by about the penalty ratio (10): require at least 3x
    assert abs(deflection[2] - deflection[1]) < abs(deflection[1] - deflection[0]) / 3
    assert abs(pressure[2] - pressure[1]) < abs(pressure[1] - pressure[0]) / 3
    assert abs(pressure[2] / pressure[1] - 1) < 0.1
