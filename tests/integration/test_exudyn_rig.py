"""The element inside Exudyn's generalized-alpha solver: state handling."""

import numpy as np
import pytest

from railride.suspension import (
    COMPONENT_NAMES,
    DUMITRIU2016_REFERENCE,
    MixElementLaw,
    harmonic_response,
    run_rig,
)

pytestmark = pytest.mark.exudyn
rig = pytest.importorskip("railride.vehicle.exudyn.element_rig")
P = DUMITRIU2016_REFERENCE


@pytest.mark.parametrize("amplitude", [1e-3, 10e-3, 50e-3])
@pytest.mark.parametrize("frequency", [0.1, 1.0, 8.0, 10.0])
def test_exudyn_rig_matches_closed_form(amplitude, frequency):
    # Issue tolerance: 0.5 % in S and D.
    result = rig.run_exudyn_rig(P, amplitude, frequency, steps_per_cycle=200)
    closed = harmonic_response(P, amplitude, frequency)
    assert result.method == "exudyn"
    assert result.stiffness == pytest.approx(closed.stiffness, rel=5e-3)
    assert result.damping == pytest.approx(closed.damping, rel=5e-3)


@pytest.mark.parametrize(("amplitude", "frequency"), [(10e-3, 6.0), (1e-3, 8.0)])
def test_exudyn_rig_equals_numpy_rig(amplitude, frequency):
    # Same law, same samples: the two integrators agree to round-off, which
    # shows the committed state follows the accepted steps only. The only
    # difference is the compression: Exudyn's prescribed coordinate differs
    # from numpy's z_o sin(wt) in the last bits (measured 4.7e-13 z_o at
    # 10 mm, 9.3e-13 z_o at 1 mm), and the forces follow it. A pointwise
    # relative comparison is meaningless where a force crosses zero (the
    # elastic force there is k z of a tiny z), so the forces are compared
    # against the loop's largest force. Measured: 4.5e-13 (10 mm, 6 Hz) and
    # 8.0e-13 (1 mm, 8 Hz) of it, components included; tolerance 1e-11.
    a = rig.run_exudyn_rig(P, amplitude, frequency, steps_per_cycle=200)
    b = run_rig(P, amplitude, frequency, steps_per_cycle=200)
    assert a.cycles == b.cycles
    np.testing.assert_allclose(a.loop.z, b.loop.z, rtol=0, atol=1e-11 * amplitude)
    scale = np.abs(b.loop.force).max()
    np.testing.assert_allclose(a.loop.force, b.loop.force, rtol=0,
                               atol=1e-11 * scale)
    for name in COMPONENT_NAMES:
        np.testing.assert_allclose(getattr(a.loop, name), getattr(b.loop, name),
                                   rtol=0, atol=1e-11 * scale)


def test_exudyn_rig_converges_as_the_step_is_halved():
    # Damping error against a run at 8x the finest step: second order
    # (fitted order > 1.5).
    steps = np.array([50, 100, 200, 400])
    exact = rig.run_exudyn_rig(P, 3e-3, 8.0, 3200).damping
    errors = np.array([abs(rig.run_exudyn_rig(P, 3e-3, 8.0, int(n)).damping / exact
                           - 1) for n in steps])
    order = -np.polyfit(np.log2(steps), np.log2(errors), 1)[0]
    assert order > 1.5, errors


def _full_newton_result():
    return rig.run_exudyn_rig(P, 10e-3, 1.0, steps_per_cycle=100, full_newton=True)


def test_repeated_newton_solves_do_not_corrupt_the_state():
    # A post-Newton function that reports an error once per step makes Exudyn
    # solve every step twice (discontinuous iteration): the user function is
    # called for many extra trials; the result is identical to the plain run.
    plain = _full_newton_result()
    seen = set()

    def repeat_every_step(mbs, t):
        key = round(t, 12)
        if key in seen:
            return [0.0, -1.0]
        seen.add(key)
        return [2.0, -1.0]  # error above tolerance 1: iterate again

    repeated = rig.run_exudyn_rig(P, 10e-3, 1.0, steps_per_cycle=100,
                                  full_newton=True, post_newton=repeat_every_step)
    assert len(seen) > 300
    assert repeated.stiffness == plain.stiffness
    assert repeated.damping == plain.damping
    np.testing.assert_array_equal(repeated.loop.force, plain.loop.force)


def test_rejected_steps_do_not_corrupt_the_state():
    # The post-Newton function rejects some steps and asks for a quarter step:
    # those attempts were evaluated but never committed. The committed history
    # must equal the law replayed over the committed (t, z), and S, D must
    # still match the closed form.
    rejected = []

    def reject(mbs, t):
        if 0.3 < t % 1.0 < 0.33 and round(t, 9) not in rejected:
            rejected.append(round(t, 9))
            return [2.0, 0.0025]
        return [0.0, -1.0]

    connectors = {}
    result = rig.run_exudyn_rig(P, 10e-3, 1.0, steps_per_cycle=100,
                                post_newton=reject, keep=connectors)
    assert len(rejected) >= 3
    record = connectors["connectors"].record("element")
    t, keep = record.time, np.concatenate([[True], np.diff(record.time) > 0])
    assert np.ptp(np.diff(t[keep])) > 1e-3  # the step size really changed
    replay = MixElementLaw(P).run(t[keep], record.z[keep])
    np.testing.assert_array_equal(replay.force, record.force[keep])
    for name in COMPONENT_NAMES:
        np.testing.assert_array_equal(getattr(replay, name),
                                      record.components[name][keep])
    closed = harmonic_response(P, 10e-3, 1.0)
    assert result.stiffness == pytest.approx(closed.stiffness, rel=5e-3)
    assert result.damping == pytest.approx(closed.damping, rel=5e-3)


def test_exudyn_rig_rejects_bad_input():
    with pytest.raises(ValueError, match="steps_per_cycle=4 is invalid"):
        rig.run_exudyn_rig(P, 1e-3, 1.0, steps_per_cycle=4)
    with pytest.raises(ValueError, match="allowed: frequency > 0 Hz"):
        rig.run_exudyn_rig(P, 1e-3, -1.0)
    with pytest.raises(TypeError, match="spectral_radius is a str; allowed: a number"):
        rig.run_exudyn_rig(P, 1e-3, 1.0, spectral_radius="0.6")
    with pytest.raises(ValueError, match="spectral_radius=1.5 is invalid"):
        rig.run_exudyn_rig(P, 1e-3, 1.0, spectral_radius=np.float64(1.5))
    with pytest.raises(TypeError, match="post_newton is a str; allowed: a function"):
        rig.run_exudyn_rig(P, 1e-3, 1.0, post_newton="yes")
