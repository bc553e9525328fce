"""Basin hopping: completeness on N = 5, rediscovery of a deleted cluster, reproducibility."""
import copy

import numpy as np
import pytest

from landscape.sampling.basin import hop
from landscape.settings import HoppingSettings


@pytest.mark.parametrize("key", [(3, 2), (2, 3)])
def test_n5_nothing_new_and_every_cluster_visited(catalog_12_6, key):
    entry = catalog_12_6.entries[key]
    report = hop(entry, catalog_12_6.potential, catalog_12_6.settings,
                 HoppingSettings(steps=600, chains=2, seed=3), workers=1)
    assert report.new_clusters == []
    assert {k[0] for k in report.visited_known} == {c.index for c in entry.clusters}


def test_same_seed_same_chains_whatever_the_workers(catalog_12_6):
    entry = catalog_12_6.entries[(3, 3)]
    settings = HoppingSettings(steps=150, chains=3, seed=11)
    one = hop(entry, catalog_12_6.potential, catalog_12_6.settings, settings, workers=1)
    two = hop(entry, catalog_12_6.potential, catalog_12_6.settings, settings, workers=2)
    assert np.array_equal(one.visits, two.visits)
    assert one.first_seen == two.first_seen
    other = hop(entry, catalog_12_6.potential, catalog_12_6.settings,
                HoppingSettings(steps=150, chains=3, seed=12), workers=1)
    assert not np.array_equal(one.visits, other.visits)


def _chain_step_by_step(task):
    """run_chain as a plain loop: every quench classified by the numpy/pynauty reference path."""
    from landscape.sampling.basin import ChainResult
    from landscape.optimisation.classify import FRAGMENTED, KNOWN, UNSTABLE
    from landscape.identity.minima_index import MinimaIndex
    hopping, classifier = task.hopping, task.classifier
    rng = np.random.default_rng(np.random.SeedSequence(hopping.seed).spawn(hopping.chains)[task.chain])
    species = task.species.astype(np.int64)
    x, u, current = task.start_positions.ravel().copy(), task.start_energy, task.start_index
    result = ChainResult(np.zeros(hopping.steps, dtype=np.int64))
    found = MinimaIndex(classifier.settings.energy_tol, classifier.settings.geometry_tol)
    small, large = np.nonzero(species == 0)[0], np.nonzero(species == 1)[0]
    for step in range(hopping.steps):
        y = x.copy()
        if small.size and large.size and rng.random() < hopping.swap_probability:
            i, j = rng.choice(small), rng.choice(large)
            y[2 * i:2 * i + 2], y[2 * j:2 * j + 2] = x[2 * j:2 * j + 2].copy(), x[2 * i:2 * i + 2].copy()
        else:
            y += rng.normal(0.0, hopping.step_size, y.shape)
        xs, us, gs = classifier.quench(y[None, :], species, hopping.pull)
        outcome = classifier.classify_full(xs[0], us[0], gs[0], species)
        if outcome.kind == UNSTABLE:
            result.unstable += 1
        elif outcome.kind == FRAGMENTED:
            result.fragmented += 1
        else:
            if outcome.kind == KNOWN:
                key, state = (outcome.index, outcome.variant), outcome.index
            else:
                k = found.add(outcome.cluster)[0] + 1
                key, state = ("new", k), -k
            result.first_seen.setdefault(key, step + 1)
            du = us[0] - u
            if du <= 0.0 or rng.random() < np.exp(-du / hopping.temperature):
                x, u, current = xs[0], us[0], state
        result.visits[step] = current
    result.new_clusters = found.items
    return result


@pytest.mark.parametrize("fixture", ["catalog_12_6", "catalog_30_50"])
def test_chain_kernel_takes_the_steps_of_the_step_by_step_chain(fixture, request):
    """The kernel's chain (look-ups in numba, the rest in Python) against the reference loop, on
    a classifier that lacks every third minimum, so that misses, new minima and learnt keys occur."""
    from landscape.sampling.basin import chain_tasks, run_chain
    from landscape.optimisation.classify import Classifier
    from landscape.identity.minima_index import MinimaIndex
    catalog = request.getfixturevalue(fixture)
    entry = catalog.entries[(3, 3)]
    kept = [m for k, m in enumerate(entry.all_minima()) if k % 3]
    classifier = Classifier(MinimaIndex.of(kept, catalog.settings), len(entry.clusters), catalog.potential,
                            catalog.settings)
    entry = copy.copy(entry)
    entry.clusters = [c for c in entry.clusters if any(c is m for m in kept)]
    for task in chain_tasks(entry, classifier, HoppingSettings(steps=400, chains=2, seed=4)):
        fast, reference = run_chain(task), _chain_step_by_step(task)
        assert np.array_equal(fast.visits, reference.visits)
        assert list(fast.first_seen.items()) == list(reference.first_seen.items())
        assert (fast.unstable, fast.fragmented) == (reference.unstable, reference.fragmented)
        assert [(c.certificate, c.energy) for c in fast.new_clusters] == \
            [(c.certificate, c.energy) for c in reference.new_clusters]
        assert fast.new_clusters and (fast.visits > 0).sum() > 100    # both kinds of step were taken
