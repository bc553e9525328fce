"""The one parallel seam: results in task order, independent of the worker count."""
import os

import pytest

from landscape.parallel import Pool, map_tasks


def square_and_pid(x):
    return x * x, os.getpid()


def fails_on_three(x):
    if x == 3:
        raise ValueError("three")
    return x


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_order_and_values_do_not_depend_on_workers(workers):
    seen = []
    out = map_tasks(square_and_pid, range(20), workers, progress=seen.append)
    assert [v for v, _ in out] == [x * x for x in range(20)]
    assert seen == out
    if workers == 1:
        assert {pid for _, pid in out} == {os.getpid()}


def test_a_failing_task_raises_in_the_parent_and_the_pool_is_gone():
    with pytest.raises(ValueError, match="three"):
        with Pool(2) as pool:
            list(pool.map(fails_on_three, range(8)))
    assert pool._executor is None
