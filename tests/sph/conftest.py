import numpy as np
import pytest

from isphcli.sph.neighbors import Box, NeighborList


def lattice(n, dx, jitter=0.0, seed=0, periodic=False):
    """n × n lattice of spacing dx on [0, n dx)², optionally perturbed by jitter·dx."""
    g = (np.arange(n) + 0.5) * dx
    x, y = np.meshgrid(g, g, indexing="ij")
    x = x.ravel().copy()
    y = y.ravel().copy()
    if jitter:
        rng = np.random.default_rng(seed)
        x += jitter * dx * rng.uniform(-1, 1, x.size)
        y += jitter * dx * rng.uniform(-1, 1, y.size)
    if periodic:
        x %= n * dx
        y %= n * dx
    return x, y


def _box(x, y, length, periodic):
    if periodic:
        return Box(0.0, 0.0, length, length, True, True)
    return Box(x.min() - 1e-9, y.min() - 1e-9, x.max() - x.min() + 2e-9, y.max() - y.min() + 2e-9, False, False)


def neighbours(x, y, h, length, periodic=False, skin=0.0):
    box = _box(x, y, length, periodic)
    nl = NeighborList(x.size, box, 3.0 * h, skin * h)
    nl.build(x, y)
    return box.as_tuple(), nl


@pytest.fixture
def make_lattice():
    return lattice


@pytest.fixture
def make_neighbours():
    return neighbours


def operators(x, y, h, length, periodic=False, skin=0.0, colour=None, by_moment=False):
    """``ParticleOperators`` at x, y in the box of ``neighbours``."""
    from isphcli.sph.pairs import ParticleOperators

    return ParticleOperators.at(x, y, _box(x, y, length, periodic), h, colour=colour, by_moment=by_moment, skin=skin)


@pytest.fixture
def make_operators():
    return operators
