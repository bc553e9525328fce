"""Drawing a contact graph: exact where the graph allows it, never where it does not."""
import numpy as np

from landscape.optimisation.embed import built_starts, embed_batch

TARGET = np.array([[0.8, 0.95], [0.95, 1.12]])
APART = 1.3 * TARGET


def test_a_triangle_with_a_tail_is_drawn_at_its_targets(rng):
    adjacency = np.zeros((4, 4), dtype=np.uint8)
    for i, j in ((0, 1), (1, 2), (0, 2), (2, 3)):
        adjacency[i, j] = adjacency[j, i] = 1
    species = np.array([0, 0, 1, 1])
    starts = built_starts(adjacency, species, TARGET, rng.random((4, 4, 4)), 1e-3 * rng.standard_normal((4, 8)))
    xs, fs = embed_batch(starts, adjacency, species, TARGET, APART, 3000)
    for x in xs:
        p = x.reshape(4, 2)
        r = np.linalg.norm(p[:, None] - p[None], axis=-1)
        for i in range(4):
            for j in range(i + 1, 4):
                t = TARGET[species[i], species[j]]
                if adjacency[i, j]:
                    assert abs(r[i, j] - t) < 1e-6
                else:
                    assert r[i, j] >= APART[species[i], species[j]] - 1e-6
    assert (fs < 1e-12).all()


def test_four_mutual_contacts_cannot_be_drawn(rng):
    adjacency = (1 - np.eye(4)).astype(np.uint8)
    species = np.ones(4, dtype=np.int64)
    starts = rng.uniform(-1, 1, size=(6, 8))
    _, fs = embed_batch(starts, adjacency, species, TARGET, APART, 3000)
    assert (fs > 1e-3).all()


def test_the_built_starts_are_fixed_by_their_random_numbers(rng):
    adjacency = (1 - np.eye(5)).astype(np.uint8)
    adjacency[0, 4] = adjacency[4, 0] = 0
    species = np.array([0, 1, 0, 1, 1])
    u, j = rng.random((3, 5, 4)), rng.standard_normal((3, 10))
    assert np.array_equal(built_starts(adjacency, species, TARGET, u, j), built_starts(adjacency, species, TARGET, u, j))
