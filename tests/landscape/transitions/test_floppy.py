"""Floppy walks: the kept contacts keep their lengths, the broken one opens, a new contact ends it."""
import numpy as np

from landscape.transitions.floppy import NEW_CONTACT, NOT_FLOPPY, floppy_modes, floppy_walk

SPECIES = np.zeros(4, dtype=np.int64)
CONTACT = np.full((2, 2), 1.2)
OVERLAP = np.full((2, 2), 0.95)


def rhombus():
    """Four unit disks, two equilateral triangles sharing the edge 0-1: five contacts."""
    h = np.sqrt(3.0) / 2.0
    x = np.array([0.0, 0.0, 1.0, 0.0, 0.5, h, 0.5, -h])
    pairs = np.array([(0, 1), (0, 2), (1, 2), (0, 3), (1, 3)], dtype=np.int64)
    return x, pairs


def lengths(x, pairs):
    return np.array([np.hypot(x[2 * a] - x[2 * b], x[2 * a + 1] - x[2 * b + 1]) for a, b in pairs])


def test_the_rhombus_is_rigid_and_one_contact_fewer_leaves_one_floppy_mode():
    x, pairs = rhombus()
    assert floppy_modes(x, pairs).shape[0] == 0
    assert floppy_modes(x, pairs[1:]).shape[0] == 1


def test_breaking_the_short_diagonal_walks_to_the_other_rhombus():
    x, pairs = rhombus()
    path, end = floppy_walk(x, SPECIES, CONTACT, OVERLAP, 0, 1, pairs[1:], 0.01, 1000)
    assert end == NEW_CONTACT
    assert np.allclose(lengths(path[-1], pairs[1:]), 1.0, atol=1e-6)       # the kept contacts held
    r01 = [np.hypot(p[0] - p[2], p[1] - p[3]) for p in path]
    assert np.all(np.diff(r01) > 0)                                         # the broken one opened
    # the walk stops at the first new contact: the long diagonal 2-3, now within the contact distance
    r23 = np.hypot(path[-1][4] - path[-1][6], path[-1][5] - path[-1][7])
    assert r23 < CONTACT[0, 0] <= np.hypot(path[-2][4] - path[-2][6], path[-2][5] - path[-2][7])


def test_a_contact_whose_loss_leaves_the_cluster_rigid_has_no_walk():
    x, pairs = rhombus()
    extra = np.vstack([pairs, [(2, 3)]])        # not a real contact, but a sixth constraint
    path, end = floppy_walk(x, SPECIES, CONTACT, OVERLAP, 0, 1, extra[1:], 0.01, 100)
    assert end == NOT_FLOPPY and len(path) == 1


def test_a_pair_whose_only_contact_breaks_walks_apart():
    """N = 2: no contact is kept, so there is nothing to project back onto; the pair just separates."""
    x = np.array([0.0, 0.0, 1.0, 0.0])
    species = np.zeros(2, dtype=np.int64)
    path, end = floppy_walk(x, species, CONTACT, OVERLAP, 0, 1, np.zeros((0, 2), dtype=np.int64), 0.01, 50)
    assert end != NOT_FLOPPY and len(path) > 1
    r01 = [np.hypot(p[0] - p[2], p[1] - p[3]) for p in path]
    assert np.all(np.diff(r01) > 0)
