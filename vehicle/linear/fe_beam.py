"""Free-free Euler-Bernoulli beams by finite elements: a carbody's bending modes.

A carbody with its mass along it (uniform or not) and equipment hung under
the floor (point masses at any position) is a free-free beam whose bending
modes railride needs beyond the first: the second (antisymmetric) bending
mode, and the shapes at any point along the car. :func:`free_free_beam`
assembles the beam from cubic Hermite elements (deflection and slope at
each node, consistent mass), adds each point mass through the shape
functions at its own position, and solves the generalised eigenproblem
K phi = omega^2 M phi; the two rigid-body modes (bounce and pitch) are left
out. The element's properties are taken at its middle.

This is groundwork for a carbody with N modes (the modes are not yet
coupled to the coach); its numbers are checked against the closed form of
the uniform beam and an independent solution of the continuous beam with a
central mass (tests).

References
----------
.. [1] R. D. Blevins, Formulas for Natural Frequency and Mode Shape,
   Krieger, 1979/2001, Table 8-1 (free-free beam: lambda_1 = 4.73004074,
   lambda_2 = 7.85320462).
.. [2] M. Petyt, Introduction to Finite Element Vibration Analysis, 2nd ed.,
   Cambridge University Press, 2010, ch. 3 (the Hermite beam element and its
   consistent mass matrix).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...units import Allowed, checked_value, parse_quantity

__all__ = ["BeamModes", "free_free_beam"]


@dataclass(frozen=True)
class BeamModes:
    """The flexible modes of a free-free beam, lowest first.

    Attributes
    ----------
    length : float
        Beam length L [m]; positions x run from -L/2 (rear) to L/2 (front).
    frequency : numpy.ndarray
        Undamped natural frequencies [Hz].
    kinds : tuple of str
        "symmetric bending", "antisymmetric bending" or "bending" (a beam
        whose mass is not symmetric about its centre).
    modal_mass : numpy.ndarray
        Modal mass of each mode with its shape 1 at the front end, x = L/2
        [kg].
    """

    length: float
    frequency: np.ndarray
    kinds: tuple
    modal_mass: np.ndarray
    _nodes: np.ndarray
    _vectors: np.ndarray  # nodal (w, w') per mode, shape 1 at the front end

    def shape(self, mode: int, x) -> np.ndarray:
        """Mode shape at positions x from the centre, 1 at the front end [m/m]."""
        x = np.asarray(x, dtype=float)
        if np.any(np.abs(x) > self.length / 2 + 1e-9):
            raise InputError(f"position outside the beam; allowed: -{self.length / 2:g}"
                             f" to {self.length / 2:g} m from its centre")
        element, local, h = _locate(self._nodes, x)
        n = _hermite(local, h)
        v = self._vectors[:, mode]
        dofs = np.stack([2 * element, 2 * element + 1, 2 * element + 2,
                         2 * element + 3], axis=-1)
        return np.sum(n * v[dofs], axis=-1)


def _locate(nodes, x):
    """Element index, local coordinate and element length of positions x."""
    h = nodes[1] - nodes[0]
    element = np.clip(((np.asarray(x) - nodes[0]) / h).astype(int), 0, nodes.size - 2)
    return element, np.asarray(x) - nodes[element], h


def _hermite(s, h):
    """Cubic Hermite shape functions at local coordinate s in [0, h]."""
    r = np.asarray(s, dtype=float) / h
    return np.stack([1 - 3 * r**2 + 2 * r**3, h * (r - 2 * r**2 + r**3),
                     3 * r**2 - 2 * r**3, h * (-r**2 + r**3)], axis=-1)


def _property(value, x, name: str, unit: str) -> np.ndarray:
    out = np.asarray(value(x) if callable(value) else np.full_like(x, value),
                     dtype=float)
    if out.shape != x.shape or not np.all(np.isfinite(out)) or np.any(out <= 0):
        raise InputError(f"{name} must be finite and > 0 {unit} along the beam")
    return out


def free_free_beam(length: float, mass_per_length: float | Callable,
                   bending_stiffness: float | Callable, point_masses=(),
                   modes: int = 4, elements: int = 120) -> BeamModes:
    """The lowest flexible modes of a free-free beam with point masses.

    Parameters
    ----------
    length : float or str
        Length L [m] ("24.5 m").
    mass_per_length : float, str or callable
        Mass per length [kg/m] ("1.3 t/m"), or a function of x from the
        centre [kg/m].
    bending_stiffness : float, str or callable
        EI [N*m^2] ("2e9 N*m^2"), or a function of x from the centre [N*m^2].
    point_masses : sequence of (float or str, float or str)
        (position x from the centre [m], mass [kg]) of each point mass.
    modes : int
        Flexible modes returned, 1 to 20 [-].
    elements : int
        Hermite elements, an even number from 20 to 2000 (even: a node at the
        centre) [-].

    Returns
    -------
    BeamModes

    Raises
    ------
    InputError
        For a non-positive length, property or mass, a point mass off the
        beam, or a number of modes or elements outside the range.
    """
    owner = "free_free_beam()"
    length = checked_value("length", length, Allowed("m"), owner)
    if not callable(mass_per_length):
        mass_per_length = checked_value("mass_per_length", mass_per_length,
                                        Allowed("kg/m"), owner)
    if not callable(bending_stiffness):
        bending_stiffness = checked_value("bending_stiffness", bending_stiffness,
                                          Allowed("N*m^2"), owner)
    if int(modes) != modes or not 1 <= modes <= 20:
        raise InputError(f"modes={modes!r}; allowed: 1 to 20")
    if int(elements) != elements or elements % 2 or not 20 <= elements <= 2000:
        raise InputError(f"elements={elements!r}; allowed: an even number, 20 to 2000")
    nodes = np.linspace(-length / 2, length / 2, int(elements) + 1)
    h = nodes[1] - nodes[0]
    middles = 0.5 * (nodes[1:] + nodes[:-1])
    m = _property(mass_per_length, middles, "mass_per_length", "kg/m")
    ei = _property(bending_stiffness, middles, "bending_stiffness", "N*m^2")
    size = 2 * nodes.size
    stiffness, mass = np.zeros((size, size)), np.zeros((size, size))
    k_e = np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                    [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]
                   ) / h**3
    m_e = np.array([[156, 22 * h, 54, -13 * h],
                    [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                    [54, 13 * h, 156, -22 * h],
                    [-13 * h, -3 * h * h, -22 * h, 4 * h * h]]) * h / 420
    for e in range(nodes.size - 1):
        dofs = slice(2 * e, 2 * e + 4)
        stiffness[dofs, dofs] += ei[e] * k_e
        mass[dofs, dofs] += m[e] * m_e
    for position, point in point_masses:
        point = checked_value("point mass", point, Allowed("kg"), owner)
        position = parse_quantity(position, "m", f"{owner} point mass position")
        if not abs(position) <= length / 2:
            raise InputError(f"point mass at x = {position!r} m is off the beam; "
                             f"allowed: -{length / 2:g} to {length / 2:g} m")
        element, local, _ = _locate(nodes, np.array([position]))
        n = _hermite(local, h)[0]
        dofs = slice(2 * int(element[0]), 2 * int(element[0]) + 4)
        mass[dofs, dofs] += point * np.outer(n, n)
    from scipy.linalg import eigh

    values, vectors = eigh(stiffness, mass, subset_by_index=[0, 1 + int(modes)])
    vectors = vectors[:, 2:]  # bounce and pitch: omega = 0
    # Rayleigh quotients: the eigenvalues to second order in the vectors'
    # round-off (the solver's own carry about 1e-7 of the large stiffness
    # eigenvalues of the fine mesh)
    values = (np.einsum("im,ij,jm->m", vectors, stiffness, vectors)
              / np.einsum("im,ij,jm->m", vectors, mass, vectors))
    front = vectors[-2]
    vectors = vectors / front  # shape 1 at the front end
    modal_mass = np.einsum("im,ij,jm->m", vectors, mass, vectors)
    beam = BeamModes(float(length), np.sqrt(np.maximum(values, 0)) / (2 * math.pi),
                     (), modal_mass, nodes, vectors)
    probe = np.linspace(0, length / 2, 9)
    kinds = []
    for k in range(int(modes)):
        ahead, behind = beam.shape(k, probe), beam.shape(k, -probe)
        if np.allclose(ahead, behind, atol=1e-6):
            kinds.append("symmetric bending")
        elif np.allclose(ahead, -behind, atol=1e-6):
            kinds.append("antisymmetric bending")
        else:
            kinds.append("bending")
    return BeamModes(beam.length, beam.frequency, tuple(kinds), modal_mass, nodes,
                     vectors)
