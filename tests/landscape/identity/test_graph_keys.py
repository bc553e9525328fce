"""The classification kernels against plain numpy: fingerprints, bubble order, graph keys, connectivity."""
import numpy as np
import pytest

from landscape.optimisation.batch_minimize import quench_batch
from landscape.identity.graph_keys import block_keys, fingerprint_of, graph_key, pair_distances, relabelled_keys
from landscape.identity.labels import certificate
from landscape.potentials.pair import Potential


def _reference(x, species, r_contact):
    """(connected, key, order, fingerprint) the numpy way."""
    N = species.size
    p = x.reshape(N, 2)
    r = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(-1))
    adjacency = (r < r_contact[species[:, None], species[None, :]]) & ~np.eye(N, dtype=bool)
    total = np.where(np.eye(N, dtype=bool), 0.0, r).sum(1)
    rounded = np.round(total * 1e6).astype(np.int64)
    order = np.lexsort((np.arange(N), rounded, adjacency.sum(1), species))
    seen, frontier = {0}, [0]
    while frontier:
        i = frontier.pop()
        for j in np.nonzero(adjacency[i])[0]:
            if j not in seen:
                seen.add(int(j))
                frontier.append(int(j))
    iu, ju = np.triu_indices(N, 1)
    kinds = species[iu] + species[ju]
    fingerprint = np.concatenate([np.sort(r[iu, ju][kinds == k]) for k in range(3)])
    return len(seen) == N, adjacency[np.ix_(order, order)].astype(np.uint8).ravel(), order, fingerprint


def _configurations(potential, species, runs, seed):
    rng = np.random.default_rng(seed)
    starts = rng.uniform(0.0, 3.5, (runs, 2 * species.size))
    minima = quench_batch(starts, species, *potential.tables(), 1e-10, 10000, 0.1, 0.02, 1e-6)[0]
    # a square lattice (ties in every criterion) and a straight chain among them
    lattice = np.array([[i % 3, i // 3] for i in range(species.size)], dtype=float).ravel() * 1.12
    chain = np.array([[i * 1.12, 0.0] for i in range(species.size)]).ravel()
    return np.vstack([starts, minima, lattice, chain])


@pytest.mark.parametrize("n_s, n_l", [(3, 3), (4, 4), (0, 7), (9, 0)])
def test_keys_orders_fingerprints_are_numpys(n_s, n_l):
    potential = Potential()
    species = np.array([0] * n_s + [1] * n_l, dtype=np.int64)
    xs = _configurations(potential, species, 200, seed=n_s * 10 + n_l)
    connected, keys, orders, fps = block_keys(xs, species, potential.r_inflection)
    for k, x in enumerate(xs):
        c, key, order, fp = _reference(x, species, potential.r_inflection)
        assert connected[k] == c
        assert np.array_equal(orders[k], order)
        assert np.array_equal(keys[k], key)
        assert np.array_equal(fps[k], fp)
    assert connected.any() and not connected.all()


def test_a_fingerprint_sorts_nan_last_as_numpy_does():
    species = np.array([0, 0, 1, 1], dtype=np.int64)
    x = np.random.default_rng(1).uniform(0, 2, 8)
    r = pair_distances(x)
    r[0, 2] = r[2, 0] = np.nan
    r[1, 3] = r[3, 1] = np.nan
    iu, ju = np.triu_indices(4, 1)
    kinds = species[iu] + species[ju]
    expected = np.concatenate([np.sort(r[iu, ju][kinds == k]) for k in range(3)])
    assert np.array_equal(fingerprint_of(r, species), expected, equal_nan=True)


def _renumbered(x, perm):
    """x (2N,) with bubble perm[a] moved to place a."""
    return x.reshape(-1, 2)[perm].ravel()


@pytest.mark.parametrize("n_s, n_l", [(3, 3), (4, 4), (0, 7)])
def test_every_renumbering_gives_one_of_the_relabelled_keys(n_s, n_l):
    potential = Potential()
    species = np.array([0] * n_s + [1] * n_l, dtype=np.int64)
    xs = _configurations(potential, species, 60, seed=n_l)
    rng = np.random.default_rng(7)
    for x in xs:
        keys = {k.tobytes() for k in relabelled_keys(x, species, potential.r_inflection, 10**6)}
        assert relabelled_keys(x, species, potential.r_inflection, 10**6)[0].tobytes() == \
            graph_key(pair_distances(x), species, potential.r_inflection)[1].tobytes()
        for _ in range(20):
            # a renumbering within each species keeps the species vector
            perm = np.concatenate([rng.permutation(np.nonzero(species == s)[0]) for s in (0, 1)])
            _, key, _ = graph_key(pair_distances(_renumbered(x, perm)), species, potential.r_inflection)
            assert key.tobytes() in keys


def test_relabelled_keys_are_one_coloured_graph_and_capped():
    # the 3 x 3 square lattice: the centre, four edge and four corner bubbles tie within their kinds
    species = np.ones(9, dtype=np.int64)
    lattice = np.array([[i % 3, i // 3] for i in range(9)], dtype=float).ravel()   # sides in contact
    r_contact = Potential().r_inflection
    keys = relabelled_keys(lattice, species, r_contact, 10**6)
    assert keys.shape[0] == 4 * 3 * 2 * 4 * 3 * 2       # 4! orders of the edges x 4! of the corners
    ordered = np.sort(species)
    labels = {certificate(k.reshape(9, 9).astype(bool), ordered) for k in keys}
    assert len(labels) == 1
    assert len({k.tobytes() for k in keys}) > 1            # not every renumbering is a symmetry
    assert relabelled_keys(lattice, species, r_contact, 575).shape[0] == 1


def test_key_order_and_fingerprint_sort_as_numpy_does():
    """The hand-written sorts (cheap to compile) give numpy's stable argsorts and np.sort exactly."""
    import numpy as np

    from landscape.identity.graph_keys import _key_order, fingerprint_of, pair_distances
    rng = np.random.default_rng(5)
    for _ in range(500):
        N = int(rng.integers(2, 12))
        species, degree, rounded = rng.integers(0, 2, N), rng.integers(0, 4, N), rng.integers(0, 5, N)
        ref = np.arange(N)
        for criterion in (rounded, degree, species):          # least significant first, each stable
            ref = ref[np.argsort(criterion[ref], kind="mergesort")]
        assert np.array_equal(_key_order(species, degree, rounded), ref)
        r = pair_distances(rng.normal(size=2 * N))
        i, j = np.triu_indices(N, 1)
        kinds = species[i] + species[j]
        assert np.array_equal(fingerprint_of(r, species), np.concatenate([np.sort(r[i, j][kinds == k]) for k in range(3)]))
