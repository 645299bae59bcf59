"""Check 1: Exudyn's eigenvalue analysis against the hand-assembled equations."""

import math

import numpy as np
import pytest

from vehicle.equations import classify_modes, vehicle_equations
from vehicle.parameters import REFERENCE_COACH
from vehicle.secondary import SecondarySuspension

pytestmark = pytest.mark.exudyn
model = pytest.importorskip("vehicle.model")
P = REFERENCE_COACH


@pytest.mark.parametrize("variant", ["linear", "equivalent-linear", "nonlinear"])
@pytest.mark.parametrize("bending", [6.0, 8.0, 10.0])
def test_exudyn_modes_match_independent_assembly(variant, bending):
    # Exudyn assembles the parts and connectors itself; the numpy equations
    # are assembled by hand. Issue tolerance 0.5 %; they agree to round-off.
    p = P.replace(carbody_bending_frequency=bending)
    secondary = SecondarySuspension(variant)
    eq = vehicle_equations(p, secondary)
    reference = eq.modes()
    exudyn = classify_modes(eq, *model.exudyn_modes(p, secondary))
    assert len(exudyn) == len(reference) == 7
    for a, b in zip(exudyn, reference, strict=True):
        assert a.frequency == pytest.approx(b.frequency, rel=5e-3)
        assert a.damping_ratio == pytest.approx(b.damping_ratio, rel=5e-3, abs=1e-6)
    names = sorted(m.name.split(" (")[0] for m in exudyn)
    assert names == sorted(["carbody bounce", "carbody pitch", "carbody bending",
                            "bogie bounce", "bogie bounce", "bogie pitch",
                            "bogie pitch"])


def test_free_carbody_bends_at_the_parameter_in_exudyn():
    import exudyn as exu
    from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2
    from exudyn.solver import ComputeODE2Eigenvalues

    from vehicle.carbody import carbody_matrices

    for f in (6.5, 8.0, 9.5):
        c = carbody_matrices(P.replace(carbody_bending_frequency=f))
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        node = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * 3,
                                           initialCoordinates=[0.0] * 3,
                                           initialCoordinates_t=[0.0] * 3,
                                           numberOfODE2Coordinates=3))
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=c.mass,
                                        stiffnessMatrix=c.stiffness))
        mbs.Assemble()
        values, _ = ComputeODE2Eigenvalues(mbs)
        freqs = np.sqrt(np.abs(np.sort(values))) / (2 * math.pi)
        assert freqs[2] == pytest.approx(f, rel=1e-9)
        assert freqs[1] < 1e-3


def test_modes_cli_json(capsys):
    import json

    from scenarios.cli import main

    assert main(["modes", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    names = [m["name"] for m in data["modes"]]
    assert names[0] == "carbody bounce" and names[1] == "carbody pitch"
    assert "carbody bending" in names
    assert all(m["frequency"] > 0 and 0 < m["damping_ratio"] < 1
               for m in data["modes"])
    assert data["parameters"]["carbody_mass"] == 32000.0
    bending = next(m for m in data["modes"] if m["name"] == "carbody bending")
    assert bending["frequency"] == pytest.approx(8.0, rel=0.02)
