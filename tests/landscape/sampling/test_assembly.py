"""Protocol 2 as a Markov chain over pieces: the chain by hand, conservation, seeds, and the
first steps against the protocol itself."""
import numpy as np
import pytest

from landscape.errors import InputError
from landscape.model.composition import species_array
from landscape.sampling import assembly
from landscape.sampling.assembly import FRAGMENTS, NOT_PLACED, OTHER, Step, predict_insertion
from landscape.sampling.dynamics import insertion_runs
from landscape.sampling.protocols import run_seeds
from landscape.sampling.quench import box_side
from landscape.settings import InsertionSettings

L, S = (0, 1, "1"), (1, 0, "1")
DIMER, PAIR = (1, 1, "1"), (S, L)


def test_the_chain_of_a_two_parent_toy_network_is_the_hand_computation():
    """From a lone L: an S makes the dimer 1S1L:1 (chance 3/4) or stays apart (1/4); then a second
    S: from the dimer to 2S1L:1 or 2S1L:2 (1/2 each), from the pair apart to 2S1L:1 (1/2), to pieces
    (1/4) or not placed (1/4)."""
    first = {(L,): 1.0}
    levels = [[Step((L,), 0, 1.0, {(DIMER,): 30, PAIR: 10})],
              [Step((DIMER,), 0, 1.0, {1: 50, 2: 50}), Step(PAIR, 0, 1.0, {1: 2, FRAGMENTS: 1, NOT_PLACED: 1})]]
    final, last, lost = assembly._propagate(first, levels)
    assert final[1] == pytest.approx(3 / 4 * 1 / 2 + 1 / 4 * 1 / 2)
    assert final[2] == pytest.approx(3 / 4 * 1 / 2)
    assert lost[FRAGMENTS] == pytest.approx(1 / 16) and lost[NOT_PLACED] == pytest.approx(1 / 16)
    assert sum(final.values()) + sum(lost.values()) == pytest.approx(1.0)
    assert last[(DIMER,)][1] == pytest.approx(3 / 8) and last[PAIR][1] == pytest.approx(1 / 8)


def test_a_random_order_weighs_each_species_by_the_bubbles_still_to_come():
    assert assembly._weights("RANDOM", (2, 1), (1, 0), 1) == [(0, 0.5), (1, 0.5)]
    assert assembly._weights("RANDOM", (2, 1), (1, 1), 2) == [(0, 1.0)]
    assert assembly._weights("SLS", (2, 1), (1, 0), 1) == [(1, 1.0)]


@pytest.fixture(scope="module")
def predicted(catalog_12_6):
    settings = InsertionSettings(order="random")
    return predict_insertion(catalog_12_6, (2, 2), settings, runs=60, seed=3, workers=1, bootstrap=20)


def test_probability_is_conserved_and_reproducible(catalog_12_6, predicted):
    a = predicted
    K = len(catalog_12_6.entries[(2, 2)].clusters)
    assert a.probability.shape == (K,) and a.probability.sum() == pytest.approx(1.0)
    final = assembly._propagate({(S,): 0.5, (L,): 0.5}, a.levels)[0]
    assert sum(final.values()) + sum(a.lost.values()) == pytest.approx(1.0)
    assert set(a.lost) == {FRAGMENTS, OTHER, NOT_PLACED, "pruned"}
    for j, made in enumerate(a.through):            # the parents' shares of each cluster add up
        if a.probability[j] > 0:
            assert sum(made.values()) == pytest.approx(1.0)
    again = predict_insertion(catalog_12_6, (2, 2), InsertionSettings(order="random"), runs=60, seed=3,
                              workers=2, bootstrap=20)
    assert np.array_equal(again.probability, a.probability) and np.array_equal(again.stderr, a.stderr)
    other = predict_insertion(catalog_12_6, (2, 2), InsertionSettings(order="random"), runs=60, seed=4,
                              workers=1, bootstrap=20)
    assert not np.array_equal(other.probability, a.probability)


def test_the_first_step_matches_the_protocol(catalog_12_6):
    """From one bubble, the second either joins it or not: the model's share of dimers is the
    protocol's share of runs whose two bubbles touch at the end of the cooling (in the cell of
    0S3L, where a third L follows)."""
    settings = InsertionSettings(order="LLL")
    a = predict_insertion(catalog_12_6, (0, 3), settings, runs=3000, seed=1, bootstrap=2)
    model = a.levels[0][0].counts[((0, 2, "1"),)] / 3000
    potential = catalog_12_6.potential
    side = box_side(species_array(0, 3), potential, settings.packing)
    runs = 3000
    xs, ok = insertion_runs(run_seeds(7, runs), np.ones((runs, 2), dtype=np.int64), *potential.tables(),
                            potential.diameters, side, settings.t0, settings.rate, settings.dt, settings.gamma)
    r = np.linalg.norm(xs[ok, :2] - xs[ok, 2:], axis=1)
    protocol = np.mean(r < potential.r_inflection[1, 1])
    error = np.sqrt(protocol * (1 - protocol) / runs + model * (1 - model) / 3000)
    assert abs(model - protocol) < 4 * error


def test_bad_input_is_one_line(catalog_12_6):
    with pytest.raises(InputError, match="does not match"):
        predict_insertion(catalog_12_6, (2, 2), InsertionSettings(order="SSSL"))
    with pytest.raises(InputError, match="runs per insertion"):
        predict_insertion(catalog_12_6, (2, 2), InsertionSettings(), runs=0)
    with pytest.raises(InputError, match="no composition"):
        predict_insertion(catalog_12_6, (5, 5), InsertionSettings())


def test_the_prediction_converges_to_the_protocol_sample_as_both_grow():
    """2S2L (12,6) in the order LSLS: with 3200 repetitions per insertion and 3200 protocol runs
    the two agree within their errors, and closer than with 200 of each (two seeds each)."""
    from enumerate.grow import grow
    from landscape.potentials.pair import Potential
    from landscape.sampling.run import run_protocol
    catalog = grow(Potential(12, 6), nmax=4, workers=1)
    entry = catalog.entries[(2, 2)]
    settings = InsertionSettings(order="LSLS")
    tv = {}
    for runs in (200, 3200):
        for seed in (1, 2):
            a = predict_insertion(catalog, (2, 2), settings, runs=runs, seed=seed, workers=1, bootstrap=50)
            [sample] = run_protocol(entry, catalog.potential, catalog.settings, "insertion", runs, seed + 10,
                                    options={"order": "LSLS"}).values()
            tv[runs, seed] = 0.5 * np.abs(a.probability - sample.probability).sum()
            if runs == 3200:
                z = np.abs(a.probability - sample.probability) / np.hypot(a.stderr, sample.stderr)
                assert (z < 4).all(), (seed, a.probability, sample.probability)
    assert tv[3200, 1] + tv[3200, 2] < tv[200, 1] + tv[200, 2]
