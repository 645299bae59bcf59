"""Check 1: Exudyn's eigenvalue analysis against the hand-assembled equations."""

import math

import numpy as np
import pytest

from railride.vehicle.linear.equations import vehicle_equations
from railride.vehicle.parameters import REFERENCE_COACH
from railride.vehicle.secondary import SecondarySuspension

pytestmark = pytest.mark.exudyn
model = pytest.importorskip("railride.vehicle.exudyn.simulation")
P = REFERENCE_COACH


@pytest.mark.parametrize("variant", ["linear", "equivalent-linear", "nonlinear"])
@pytest.mark.parametrize("bending", [6.0, 8.0, 10.0])
def test_exudyn_modes_match_independent_assembly(variant, bending):
    # Exudyn assembles the parts and connectors itself; the numpy equations
    # are assembled by hand. They agree to round-off (measured 3.6e-15 in the
    # frequencies, 1.6e-14 in the damping ratios): 1e-10 leaves room for the
    # eigensolvers' own rounding, and a single mis-assembled term shows.
    p = P.replace(carbody_bending_frequency=bending)
    secondary = SecondarySuspension(variant)
    reference = vehicle_equations(p, secondary).modes()
    exudyn = model.exudyn_modes(p, secondary)
    assert len(exudyn) == len(reference) == 7
    for a, b in zip(exudyn, reference, strict=True):
        assert a.frequency == pytest.approx(b.frequency, rel=1e-10)
        assert a.damping_ratio == pytest.approx(b.damping_ratio, rel=1e-10)
    names = sorted(m.name.split(" (")[0] for m in exudyn)
    assert names == sorted(["carbody bounce", "carbody pitch", "carbody bending",
                            "bogie bounce", "bogie bounce", "bogie pitch",
                            "bogie pitch"])


def test_free_carbody_bends_at_the_parameter_in_exudyn():
    import exudyn as exu
    from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2
    from exudyn.solver import ComputeODE2Eigenvalues

    from railride.vehicle.linear.carbody import carbody_matrices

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

    from railride.scenarios.cli import main

    # The command prints Exudyn's modes of the reference coach, which equal
    # the hand-assembled ones to round-off (see above).
    assert main(["modes", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    reference = vehicle_equations(P, SecondarySuspension()).modes()
    assert [m["name"] for m in data["modes"]] == [m.name for m in reference]
    for printed, mode in zip(data["modes"], reference, strict=True):
        assert printed["frequency"] == pytest.approx(mode.frequency, rel=1e-10)
        assert printed["damping_ratio"] == pytest.approx(mode.damping_ratio,
                                                         rel=1e-10)


def test_modes_of_a_flexible_track_scenario_say_the_track_is_not_in_them(capsys):
    """railride modes dipped_joint listed the rigid-track coach's 7 modes
    without a word of the lumped track's (55.8 Hz, 435 Hz) it leaves out."""
    import json

    from railride.scenarios.cli import main

    said = ("on a rigid track: the scenario's [track] model = 'lumped' adds the "
            "wheelsets' and the track's modes, which these leave out")
    assert main(["modes", "dipped_joint", "--method", "numpy"]) == 0
    assert f"  {said}\n" in capsys.readouterr().out
    assert main(["modes", "dipped_joint", "--method", "numpy", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["track"] == said
    assert main(["modes", "ride_quality", "--method", "numpy"]) == 0
    assert "rigid track" not in capsys.readouterr().out
