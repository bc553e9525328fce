"""The classification kernels against plain numpy: fingerprints, bubble order, graph keys, connectivity."""
import numpy as np
import pytest

from landscape.optimisation.batch_minimize import quench_batch
from landscape.identity.graph_keys import block_keys, relabelled_keys
from landscape.identity.labels import certificate
from landscape.potentials.pair import Potential


def _reference(x, species, r_contact):
    """(connected, key, order, fingerprint, ties) the numpy way."""
    N = species.size
    p = x.reshape(N, 2)
    r = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(-1))
    adjacency = (r < r_contact[species[:, None], species[None, :]]) & ~np.eye(N, dtype=bool)
    total = np.where(np.eye(N, dtype=bool), 0.0, r).sum(1)
    with np.errstate(invalid="ignore"):       # a NaN sum: numba's cast gives the same integer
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
    criteria = np.stack([species, adjacency.sum(1), rounded])[:, order]
    ties = np.concatenate([[False], (criteria[:, 1:] == criteria[:, :-1]).all(0)])
    return len(seen) == N, adjacency[np.ix_(order, order)].astype(np.uint8).ravel(), order, fingerprint, ties


def _assert_numpys(xs, species, r_contact):
    connected, keys, orders, fps, ties = block_keys(xs, species, r_contact)
    for k, x in enumerate(xs):
        c, key, order, fp, tie = _reference(x, species, r_contact)
        assert connected[k] == c
        assert np.array_equal(orders[k], order)
        assert np.array_equal(keys[k], key)
        assert np.array_equal(fps[k], fp, equal_nan=True)
        assert np.array_equal(ties[k], tie)
    return connected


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
    connected = _assert_numpys(xs, species, potential.r_inflection)
    assert connected.any() and not connected.all()


def test_a_fingerprint_sorts_nan_last_as_numpy_does():
    species = np.array([0, 0, 1, 1, 1], dtype=np.int64)
    x = np.random.default_rng(1).uniform(0, 2, 10)
    x[2] = np.nan          # bubble 1: every distance to it NaN
    _assert_numpys(x[None, :], species, Potential().r_inflection)
    assert np.isnan(block_keys(x[None, :], species, Potential().r_inflection)[3]).sum() == 4


def test_ties_and_key_order_on_lattices_as_numpy_does():
    """The hand-written sorts (cheap to compile) give numpy's stable lexsort and np.sort exactly, also
    where many bubbles tie: random pieces of a square lattice in contact, N = 2 to 11, both species."""
    rng = np.random.default_rng(5)
    r_contact = Potential().r_inflection
    sites = np.array([[i, j] for i in range(4) for j in range(4)], dtype=float)
    for _ in range(300):
        N = int(rng.integers(2, 12))
        species = np.sort(rng.integers(0, 2, N)).astype(np.int64)
        x = sites[rng.choice(len(sites), N, replace=False)].ravel()
        _assert_numpys(x[None, :], species, r_contact)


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
            block_keys(x[None, :], species, potential.r_inflection)[1][0].tobytes()
        for _ in range(20):
            # a renumbering within each species keeps the species vector
            perm = np.concatenate([rng.permutation(np.nonzero(species == s)[0]) for s in (0, 1)])
            key = block_keys(_renumbered(x, perm)[None, :], species, potential.r_inflection)[1][0]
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
