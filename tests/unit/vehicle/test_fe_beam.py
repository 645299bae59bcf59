"""The finite-element free-free beam against closed forms (issue 10 groundwork).

Independent values: the uniform beam's roots beta L = 4.73004074 and
7.85320462 (Blevins, Table 8-1) and its first mode shape
(:func:`bending_mode_shape`, the closed form the coach uses today); the
continuous beam with a central point mass solved here from its own
boundary conditions (a 3 x 3 determinant), a hand check.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from railride.errors import InputError
from railride.vehicle.linear.carbody import bending_mode_shape
from railride.vehicle.linear.fe_beam import free_free_beam

L, M_L, EI = 24.0, 1300.0, 4.0e9  # a carbody-like beam: 31 t, first mode ~9 Hz


def _frequency(beta_l):
    return beta_l**2 / (2 * math.pi) * math.sqrt(EI / (M_L * L**4))


def test_uniform_beam_first_and_second_bending_against_the_closed_form():
    beam = free_free_beam(L, M_L, EI, modes=4)
    # issue: the second (antisymmetric) mode within 0.5 %; measured 1e-7
    assert beam.frequency[0] == pytest.approx(_frequency(4.73004074), rel=1e-5)
    assert beam.frequency[1] == pytest.approx(_frequency(7.85320462), rel=1e-5)
    assert beam.kinds == ("symmetric bending", "antisymmetric bending",
                          "symmetric bending", "antisymmetric bending")


def test_uniform_first_mode_shape_and_modal_mass_against_the_closed_form():
    beam = free_free_beam(L, M_L, EI, modes=1)
    x = np.linspace(-L / 2, L / 2, 201)
    closed = bending_mode_shape(x, L) / bending_mode_shape(L / 2, L)
    np.testing.assert_allclose(beam.shape(0, x), closed, atol=1e-5)
    # the modal mass of the shape 1 at the ends: m times the integral of its square
    fine = np.linspace(-L / 2, L / 2, 20001)
    expected = M_L * np.trapezoid((bending_mode_shape(fine, L)
                                   / bending_mode_shape(L / 2, L)) ** 2, fine)
    assert beam.modal_mass[0] == pytest.approx(expected, rel=1e-5)
    assert expected == pytest.approx(M_L * L / 4, rel=1e-6)  # X(end) = 2, int X^2 = L


def _central_mass_root(mass, guess):
    """beta of the first symmetric mode of the continuous beam, mass at its centre.

    Half the beam, xi from the centre: w = A ch + B sh + C cos + D sin (of
    beta xi), symmetric (w'(0) = 0: D = -B), the shear jump at the mass
    (2 EI w'''(0) = M omega^2 w(0): 4 B = (M beta / m)(A + C)), free at
    xi = L/2 (w'' = w''' = 0).
    """
    a = L / 2

    def determinant(beta):
        r = mass * beta / M_L
        matrix = np.array([
            [r, -4.0, r],
            [math.cosh(beta * a), math.sinh(beta * a) + math.sin(beta * a),
             -math.cos(beta * a)],
            [math.sinh(beta * a), math.cosh(beta * a) + math.cos(beta * a),
             math.sin(beta * a)]])
        return np.linalg.det(matrix)

    return brentq(determinant, 0.7 * guess, 1.05 * guess)


def test_a_central_point_mass_against_the_continuous_beam():
    # the determinant gives back the uniform beam without the mass
    assert _central_mass_root(0.0, 4.73 / L) * L == pytest.approx(4.73004074, rel=1e-8)
    point = 3000.0  # underfloor equipment at the centre, 10 % of the carbody
    beam = free_free_beam(L, M_L, EI, point_masses=[(0.0, point)], modes=2)
    uniform = free_free_beam(L, M_L, EI, modes=2)
    beta = _central_mass_root(point, 4.73 / L)
    expected = beta**2 / (2 * math.pi) * math.sqrt(EI / M_L)
    assert beam.frequency[0] == pytest.approx(expected, rel=1e-5)
    assert beam.frequency[0] < 0.95 * uniform.frequency[0]
    # the antisymmetric mode has a node at the centre: the mass does not move it
    # (to the eigensolver's round-off, measured 5e-9)
    assert beam.frequency[1] == pytest.approx(uniform.frequency[1], rel=1e-7)


def test_non_uniform_mass_and_two_point_masses_converge_and_are_classified():
    def mass(x):  # heavier ends (cabs, gangways), 1.3 t/m in the middle
        return M_L * (1 + 0.4 * (2 * np.asarray(x) / L) ** 4)

    masses = [(-5.3, 1800.0), (3.9, 2500.0)]  # off the nodes, not symmetric
    coarse = free_free_beam(L, mass, EI, point_masses=masses, modes=3, elements=120)
    fine = free_free_beam(L, mass, EI, point_masses=masses, modes=3, elements=480)
    np.testing.assert_allclose(coarse.frequency, fine.frequency, rtol=1e-4)
    assert coarse.kinds == ("bending",) * 3
    assert abs(coarse.shape(0, L / 2) - 1.0) < 1e-12
    # symmetric masses keep the symmetry
    even = free_free_beam(L, mass, EI, point_masses=[(-4.0, 2000.0), (4.0, 2000.0)])
    assert even.kinds[:2] == ("symmetric bending", "antisymmetric bending")


def test_units_are_read_from_strings():
    """The same beam given in SI numbers and in other units, to round-off."""
    si = free_free_beam(L, M_L, EI, point_masses=[(3.0, 500.0)], modes=2)
    given = free_free_beam(f"{L * 1000!r} mm", f"{M_L / 1000!r} t/m",
                           f"{EI / 1000!r} kN*m^2", [("3 m", "0.5 t")], modes=2)
    np.testing.assert_allclose(given.frequency, si.frequency, rtol=1e-12)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"length": 0.0}, "length=0 m is out of range; allowed: length > 0 m"),
    ({"length": "24 kg"}, "wrong kind of unit"),
    ({"mass_per_length": -1.0}, "mass_per_length=-1 kg/m is out of range"),
    ({"mass_per_length": lambda x: -x ** 0}, "mass_per_length must be finite and > 0"),
    ({"bending_stiffness": "2e9 N/m"}, "bending_stiffness: '2e9 N/m' has the wrong"),
    ({"point_masses": [(20.0, 100.0)]}, "off the beam"),
    ({"point_masses": [("0 kg", 100.0)]}, "point mass position: '0 kg'"),
    ({"point_masses": [(0.0, -5.0)]}, "point mass=-5 kg is out of range"),
    ({"modes": 0}, "modes=0"),
    ({"elements": 101}, "an even number"),
])
def test_bad_beams_are_refused(kwargs, message):
    """Each refusal names the argument and the allowed values."""
    args = {"length": L, "mass_per_length": M_L, "bending_stiffness": EI, **kwargs}
    with pytest.raises(InputError, match=message):
        free_free_beam(**args)
