"""Exponents as compile-time constants: one specialisation per exponent pair, the same numbers as
plain floats, picked by value on every call, and loaded from numba's cache by a later process."""
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest

from landscape.potentials.energy import energy_gradient
from landscape.potentials.exponents import Exponent, ExponentType
from landscape.potentials.pair import Potential


def _configuration(n=6, seed=3):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 2.5, 2 * n), np.array([0, 1] * (n // 2), dtype=np.int64)


def _u_and_g(x, species, tables):
    g = np.empty_like(x)
    return energy_gradient(x, species, *tables, g), g


@pytest.mark.parametrize("mn", [(12, 6), (30, 50), (12.5, 6)])
def test_tables_give_a_kernel_of_the_pair_with_the_numbers_of_plain_floats(mn):
    x, species = _configuration()
    tables = Potential(*mn).tables()
    assert tables[3] == Exponent(mn[0]) and tables[4] == Exponent(mn[1])
    u, g = _u_and_g(x, species, tables)
    u_plain, g_plain = _u_and_g(x, species, tables[:3] + (float(mn[0]), float(mn[1])))
    assert u == u_plain and np.array_equal(g, g_plain)       # bit for bit
    assert any(sig[5] == ExponentType(mn[0]) and sig[6] == ExponentType(mn[1])
               for sig in energy_gradient.signatures)


def test_each_call_takes_the_kernel_of_its_own_exponents():
    """Alternating pairs: a dispatcher that typed Exponents by kind rather than value would run
    the first pair's kernel for the second."""
    x, species = _configuration()
    pairs = [(12, 6), (30, 50), (12, 6), (20, 10), (30, 50)]
    for m, n in pairs:
        tables = Potential(m, n).tables()
        u, _ = _u_and_g(x, species, tables)
        u_plain, _ = _u_and_g(x, species, tables[:3] + (float(m), float(n)))
        assert u == u_plain


def test_an_exponent_is_a_number_that_pickles():
    e = Exponent(12)
    assert float(e) == 12.0 and e.value == 12.0
    assert pickle.loads(pickle.dumps(e)) == e and hash(pickle.loads(pickle.dumps(e))) == hash(e)
    assert e != Exponent(6) and e != 12.0
    assert repr(e) == "Exponent(12.0)"


_RUN = """
import numpy as np
from landscape.potentials.energy import energy
from landscape.potentials.pair import Potential
energy(np.array([0.0, 0.0, 1.1, 0.0]), np.array([0, 1]), *Potential(12, 6).tables())
print(sum(energy.stats.cache_hits.values()), sum(energy.stats.cache_misses.values()))
"""


def test_a_later_process_loads_the_pair_kernels_from_the_cache(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    runs = [subprocess.run([sys.executable, "-c", _RUN], env=env, capture_output=True, text=True, check=True)
            for _ in range(2)]
    hits_misses = [tuple(int(v) for v in r.stdout.split()) for r in runs]
    assert hits_misses == [(0, 1), (1, 0)]
