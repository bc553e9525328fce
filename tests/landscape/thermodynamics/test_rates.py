"""Graph transformation against an analytic chain, the linear solve and detailed balance."""
import numpy as np
import pytest

from landscape.cli import main
from landscape.errors import InputError
from landscape.storage.hdf5 import read_catalog, shipped_catalogs
from landscape.thermodynamics.rates import Network, first_passage, first_passage_linear, members, network


def _chain(k_ai, k_ia, k_ib, k_bi):
    """A <-> I <-> B with its rates; equilibrium weights from detailed balance."""
    K = np.zeros((3, 3))
    for i, j, k in ((0, 1, k_ai), (1, 0, k_ia), (1, 2, k_ib), (2, 1, k_bi)):
        K[j, i] += k
        K[i, i] -= k
    p_i = 1.0
    log_peq = np.log([p_i * k_ia / k_ai, p_i, p_i * k_ib / k_bi])
    return Network([(1, 0), (2, 0), (3, 0)], K, log_peq, 1.0)


@pytest.mark.parametrize("scale", [1.0, 1e-20, 1e-40])
def test_graph_transformation_is_exact_on_a_three_state_chain(scale):
    """T(A -> B) = (k_IA + k_IB) / (k_AI k_IB) + 1 / k_IB, for rates spanning many decades."""
    k_ai, k_ia, k_ib, k_bi = 2.0 * scale, 5.0, 3.0 * scale * scale, 0.5 * scale
    net = _chain(k_ai, k_ia, k_ib, k_bi)
    got = first_passage(net, np.array([0]), np.array([2]))
    assert got.mfpt == pytest.approx((k_ia + k_ib) / (k_ai * k_ib) + 1 / k_ib, rel=1e-12)
    assert got.rate_nss == pytest.approx(k_ai * k_ib / (k_ia + k_ib), rel=1e-12)


@pytest.fixture(scope="module")
def shipped():
    catalog = read_catalog(shipped_catalogs()["lj12-6_jkr"])
    return catalog, catalog.entries[(3, 3)]


@pytest.mark.parametrize("T", [0.3, 0.15])
def test_graph_transformation_equals_the_linear_solve_at_moderate_temperature(shipped, T):
    catalog, entry = shipped
    net = network(entry, catalog.potential, T)
    for a, b in [([1], [24]), ([1, 2], [10, 11, 12]), ([5], [3])]:
        s, t = members(net, a), members(net, b)
        assert first_passage(net, s, t).mfpt == pytest.approx(first_passage_linear(net, s, t), rel=1e-9)


@pytest.mark.parametrize("T", [0.3, 0.05, 0.02])
def test_the_nss_rate_constants_obey_detailed_balance(shipped, T):
    catalog, entry = shipped
    net = network(entry, catalog.potential, T)
    a, b = members(net, [1, 2]), members(net, [24])
    forward, backward = first_passage(net, a, b), first_passage(net, b, a)
    assert np.isfinite(forward.mfpt) and forward.mfpt > 0
    assert forward.rate_nss * forward.p_source == pytest.approx(backward.rate_nss * backward.p_source, rel=1e-9)


def test_one_deep_source_basin_gives_one_rate_either_way(shipped):
    catalog, entry = shipped
    net = network(entry, catalog.potential, 0.02)
    forward = first_passage(net, members(net, [1]), members(net, [24]))
    assert forward.rate == pytest.approx(forward.rate_nss, rel=1e-3)


def test_bad_sets_are_refused(shipped):
    catalog, entry = shipped
    net = network(entry, catalog.potential, 0.1)
    with pytest.raises(InputError, match="share"):
        first_passage(net, members(net, [1, 2]), members(net, [2]))
    with pytest.raises(InputError, match="no cluster 99"):
        members(net, [99])


def test_the_command(capsys):
    path = shipped_catalogs()["lj12-6_jkr"]
    assert main(["rates", path, "--composition", "3S3L", "--from", "1", "--to", "24",
                 "--temperatures", "0.02,0.1,0.3"]) == 0
    out = capsys.readouterr().out
    assert "detailed_balance" in out and out.count("\n") > 4
    assert main(["rates", path, "--composition", "3S3L", "--from", "1", "--to", "x"]) == 2


def test_committors_on_the_chain_and_against_a_linear_solve(shipped):
    from landscape.thermodynamics.rates import committors
    k_ai, k_ia, k_ib, k_bi = 2e-30, 5.0, 3e-15, 0.5
    q = committors(_chain(k_ai, k_ia, k_ib, k_bi), np.array([0]), np.array([2]))
    assert q[0] == 0 and q[2] == 1 and q[1] == pytest.approx(k_ib / (k_ia + k_ib), rel=1e-12)
    catalog, entry = shipped
    net = network(entry, catalog.potential, 0.3)
    a, b = members(net, [1]), members(net, [24])
    q = committors(net, a, b)
    rest = np.array([k for k in range(len(q)) if k not in set(a) | set(b)])
    KT = net.K.T
    rhs = -KT[np.ix_(rest, b)].sum(axis=1)                    # sum_j K[j, i] q_j = 0, q_B = 1, q_A = 0
    assert q[rest] == pytest.approx(np.linalg.solve(KT[np.ix_(rest, rest)], rhs), rel=1e-8)
    assert np.all((q >= 0) & (q <= 1))


def test_direct_rates_are_the_single_transition_states(shipped):
    from landscape.thermodynamics.rates import direct_rates
    catalog, entry = shipped
    ts = {(e0.index, e1.index) for e0, e1 in (t.ends for t in entry.transition_states)
          if e0.kind == e1.kind == "minimum" and e0.index != e1.index}
    a = min(ts)[0]
    neighbours = sorted({j for i, j in ts if i == a} | {i for i, j in ts if j == a})
    direct = direct_rates(entry, catalog.potential, [a], neighbours, 0.1)
    assert direct and all((a, b) in ts or (b, a) in ts for a, b, _, _ in direct)
    assert [d[2] for d in direct] == sorted(d[2] for d in direct)


def test_kinetic_monte_carlo_agrees_with_graph_transformation_within_its_error(shipped):
    from landscape.thermodynamics.rates import first_passage_kmc
    catalog, entry = shipped
    net = network(entry, catalog.potential, 0.3)
    for a, b in [([1], [24]), ([5], [1, 2])]:
        s, t = members(net, a), members(net, b)
        mean, err = first_passage_kmc(net, s, t, 4000, seed=3)
        assert abs(mean - first_passage(net, s, t).mfpt) < 4 * err
    assert first_passage_kmc(net, s, t, 500, seed=3) == first_passage_kmc(net, s, t, 500, seed=3)
