"""The bilayer's film-bending regularisation sized from the mesh and the film's membrane force
(film.bending: auto), its reported effect, and the director along y.

Expected values come from independent routes computed here: the film's plate modulus D_f =
E_f h^3 / (12 (1 - nu^2)) (the former default was 100 x D_f), A-B-D lamination and the
finite-strain uniform-curvature route (lce_cli.theory.bilayer_theory), and the same plate
rotated by 90 degrees with the director along x."""

import json
from pathlib import Path

import pytest

from lce_cli.config import CaseError, load_case
from lce_cli.material.thermo import ThermalLoad
from lce_cli.pipeline import run_case
from lce_cli.scenes import bilayer as B
from lce_cli.solver.continuation import load_control
from lce_cli.theory import bilayer_theory as th

CASE = Path(__file__).resolve().parents[2] / "cases" / "bilayer.yaml"
SMALL_5UM = ["geometry.length=1.5mm", "geometry.width=1.5mm", "temperature.final=35",
             "film.thickness=5um"]


def _d_f(h, E=3.25e9, nu=0.32):
    return E * h**3 / (12 * (1 - nu**2))


def solve(overrides):
    case = load_case(CASE, overrides)
    plate = B.Plate(case)
    result = load_control(plate.problem, plate.problem.initial_state(), 0.0, 1.0,
                          initial_step=0.25, min_step=1e-4, max_step=0.25, keep_states=False,
                          newton_options={"rtol": case.analysis.rtol})
    return plate, plate.curvatures(plate.problem.full_state(result.final_state, 1.0))


def test_auto_reproduces_the_former_default_for_the_shipped_case():
    """auto = 100 x D_f for 986 nm on 0.125 mm elements (so the shipped numbers stay), an
    explicit number keeps its meaning, and the shipped case's regularisation costs < 1 %
    (finite-strain route with the term against the physical film: measured 0.90 %)."""
    shipped = B.Plate(load_case(CASE))
    assert shipped.bending_sizing["rule"] == "auto"
    assert shipped.bending.modulus == pytest.approx(100 * _d_f(986e-9), rel=1e-3)
    explicit = B.Plate(load_case(CASE, ["film.bending=100"]))
    assert explicit.bending.modulus == pytest.approx(100 * _d_f(986e-9), rel=1e-12)
    assert B.Plate(load_case(CASE, ["film.bending=0"])).bending is None
    effect = shipped.regularisation_effect(1.0)["effect"]
    assert 0.005 < effect < B.REGULARISATION_LIMIT


def test_auto_does_not_grow_with_the_film_thickness_cubed():
    """The modulus follows the film's compressive membrane force, which a stiff film carries
    almost independently of its thickness: 300 nm to 2 um change it by < 3 % (100 x D_f: x 296);
    it grows as the element size squared (x 4 at 0.25 mm), which keeps the element-scale
    critical force D (pi/a)^2 fixed."""
    moduli = {h: B.Plate(load_case(CASE, [f"film.thickness={h}"])).bending.modulus
              for h in ("300nm", "986nm", "2um")}
    assert max(moduli.values()) / min(moduli.values()) < 1.03
    coarse = B.Plate(load_case(CASE, ["mesh.element_size=0.25mm"])).bending.modulus
    assert coarse == pytest.approx(4 * moduli["986nm"], rel=1e-3)


def test_five_micron_film_small_plate_keeps_its_curvatures_and_stays_a_saddle():
    """With a 5 um film the former default (100 x D_f = 3.8e-6 N m, 3 x the plate's own
    bending modulus) halved the curvatures and called the saddle a cylinder (measured
    kappa_par 14.17 /m against 33.6 laminate, shape code 2).  auto uses the film's own D_f
    there (it exceeds the mesh-based size): centre curvatures within 4 % of A-B-D (measured
    -1.2 %, -3.1 %), a saddle, and the change against the bare membrane is the finite-strain
    route's own prediction for that D_f (measured -0.93 % / -1.05 % against -0.91 % / -1.20 %)."""
    G = ThermalLoad(0.26, 0.5, 80.5, 30.0, 35.0, (1, 0, 0)).eigen_stretch_at(1.0)
    laminate = th.natural_curvature_small_strain(0.36e-3, 0.24e6, 5e-6, 3.25e9, 0.32,
                                                 *th.eigen_strains(G))
    finite = th.natural_curvature_finite_strain(0.36e-3, 0.08e6, 5e-6, 3.25e9, 0.32,
                                                G)["kappa"]
    plate, auto = solve(SMALL_5UM)
    assert plate.bending.modulus == pytest.approx(_d_f(5e-6), rel=1e-12)
    assert auto["curvature_parallel"] == pytest.approx(laminate[0], rel=0.04)
    assert auto["curvature_perpendicular"] == pytest.approx(laminate[1], rel=0.04)
    assert B.classify(auto, finite, 0.36e-3) == 1
    assert plate.regularisation_effect(1.0)["effect"] < B.REGULARISATION_LIMIT
    _, bare = solve(SMALL_5UM + ["film.bending=0"])
    with_d = th.FiniteStrainBilayer(0.36e-3, 0.08e6, 5e-6, 3.25e9, 0.32, G,
                                    bending_modulus=_d_f(5e-6)).solve()["kappa"]
    for k, key in enumerate(("curvature_parallel", "curvature_perpendicular")):
        assert auto[key] / bare[key] - 1 == pytest.approx(with_d[k] / finite[k] - 1, abs=3e-3)
    # the former default on the same plate: its effect is what the run's check reports
    old = B.Plate(load_case(CASE, SMALL_5UM + ["film.bending=100"]))
    assert old.regularisation_effect(1.0)["effect"] > 0.3


def test_director_along_y_is_the_plate_rotated():
    """Director along y on a 1.0 x 1.5 mm plate = director along x on the 1.5 x 1.0 mm plate
    turned by 90 degrees (the same mesh rotated): curvature_parallel is along the director in
    both, to 1e-6, and so are the references and the shape."""
    common = ["temperature.final=50"]
    plate_x, along_x = solve(common + ["geometry.length=1.5mm", "geometry.width=1mm"])
    plate_y, along_y = solve(common + ["geometry.length=1mm", "geometry.width=1.5mm",
                                       "lce.director=[0,1,0]"])
    assert plate_y.axis == 1 and plate_x.axis == 0
    for key in ("curvature_parallel", "curvature_perpendicular", "curvature_parallel_mean",
                "curvature_perpendicular_mean", "curvature_parallel_overall",
                "curvature_perpendicular_overall"):
        assert along_y[key] == pytest.approx(along_x[key], rel=1e-6), key
    assert along_y["curvature_parallel"] > 0 > along_y["curvature_perpendicular"]
    nat_x, nat_y = plate_x.natural(1.0), plate_y.natural(1.0)
    assert nat_y["laminate"] == pytest.approx(nat_x["laminate"], rel=1e-12)
    assert nat_y["finite"] == pytest.approx(nat_x["finite"], rel=1e-9)
    assert B.classify(along_y, nat_y["finite"], 0.36e-3) == B.classify(along_x, nat_x["finite"],
                                                                          0.36e-3)


def test_director_along_y_run_labels_by_the_director(tmp_path):
    """The shipped 2 mm square at 80 degC is a cylinder along the director; with the director
    along y the run says so (shape_axis 'director', curvature_axes parallel = y) and its
    curvatures equal the director-x run's (the square's mesh is symmetric)."""
    common = ["temperature.steps=5", "analysis.stability=false", "output.xdmf=false",
              "output.plots=false"]
    run_case(CASE, tmp_path / "x", overrides=common)
    run_case(CASE, tmp_path / "y", overrides=common + ["lce.director=[0,1,0]"])
    x, y = (json.loads((tmp_path / d / "summary.json").read_text()) for d in "xy")
    assert y["shape"] == "cylinder" and y["shape_axis"] == "director" == x["shape_axis"]
    assert y["curvature_axes"] == {"parallel": "y", "perpendicular": "x"}
    for key in ("curvature_parallel_mean", "curvature_perpendicular_mean",
                "curvature_parallel_laminate", "curvature_perpendicular_finite_strain"):
        assert y["quantities"][key] == pytest.approx(x["quantities"][key], rel=1e-6), key
    assert abs(y["quantities"]["curvature_parallel_mean"]) > abs(
        y["quantities"]["curvature_perpendicular_mean"])
    assert y["status"] == x["status"] == "ok"
    assert y["checks"]["film_bending_regularisation"]["ok"]


@pytest.mark.parametrize("director", ["[1,1,0]", "[0,0,1]", "[1,0,1]"])
def test_a_director_the_quarter_model_cannot_keep_is_refused(director):
    with pytest.raises(CaseError, match=r"lce\.director.*along x or y"):
        B.build(load_case(CASE, [f"lce.director={director}"]))
