import numpy as np
import pytest

from isphcli.cases.space3d import cubic_lattice
from isphcli.sph.space3d.neighbors import Box3


def lattice(n, dx, jitter=0.0, seed=0, periodic=False):
    """n × n × n simple cubic lattice of spacing dx on [0, n dx)³, optionally perturbed by up to jitter·dx along
    each axis (``cases.space3d.cubic_lattice``)."""
    return cubic_lattice(n, dx, jitter, seed, periodic)


def box_of(x, y, z, length, periodic):
    """The periodic cube [0, length)³, or the particles' bounding box with walls."""
    if periodic:
        return Box3(0.0, 0.0, 0.0, length, length, length, True, True, True)
    lo = [a.min() - 1e-9 for a in (x, y, z)]
    ln = [np.ptp(a) + 2e-9 for a in (x, y, z)]
    return Box3(*lo, *ln, False, False, False)


@pytest.fixture
def make_lattice():
    return lattice


def operators(x, y, z, h, length, periodic=False, skin=0.0, colour=None, by_moment=False):
    """``ParticleOperators3`` at x, y, z in the box of ``box_of``."""
    from isphcli.sph.space3d.pairs import ParticleOperators3

    return ParticleOperators3.at(x, y, z, box_of(x, y, z, length, periodic), h, colour=colour, by_moment=by_moment,
                                 skin=skin)


@pytest.fixture
def make_operators():
    return operators
