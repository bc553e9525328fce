"""The in-memory catalogue model: which completeness record a composition shows."""
from landscape.model.records import CompositionEntry, check_trials


def test_the_shown_check_is_the_one_with_most_trials_of_all_searches():
    entry = CompositionEntry(4, 4)
    thorough_hopping = {"steps_total": 1000, "quench_runs": 1000, "ran": "first"}
    with_survey = {"steps_total": 500, "quench_runs": 500, "nbhd_trials": 3000, "ran": "second"}
    quick = {"steps_total": 100, "quench_runs": 100, "nbhd_trials": 0, "ran": "third"}
    entry.record_completeness(thorough_hopping)
    assert entry.completeness["ran"] == "first"
    # fewer basin-hopping steps, but the survey's displacements make it the larger check
    entry.record_completeness(with_survey)
    assert entry.completeness["ran"] == "second"
    # a quick check later is kept in the history and does not replace it
    entry.record_completeness(quick)
    assert entry.completeness["ran"] == "second"
    assert [r["ran"] for r in entry.completeness_history] == ["first", "second", "third"]
    # among equals, the latest
    entry.record_completeness(dict(with_survey, ran="fourth"))
    assert entry.completeness["ran"] == "fourth"


def test_check_trials_counts_what_ran():
    assert check_trials({"steps_total": 120, "quench_runs": 300}) == 420       # before the survey
    assert check_trials({"steps_total": 120, "quench_runs": 0, "nbhd_trials": 60}) == 180
    assert check_trials({}) == 0


def test_the_basin_sample_is_the_named_one_else_the_largest_quench_sample():
    import pytest
    from types import SimpleNamespace
    from landscape.errors import InputError
    entry = CompositionEntry.__new__(CompositionEntry)
    entry.n_s, entry.n_l = 2, 2
    sample = lambda name, protocol, classified: SimpleNamespace(name=name, protocol=protocol, classified=classified)
    entry.samples = {"c": sample("c", "cooling", 900)}
    assert entry.basin_sample() is None
    entry.samples.update(q1=sample("q1", "quench", 300), q2=sample("q2", "quench", 500))
    assert entry.basin_sample().name == "q2"
    assert entry.basin_sample("q1").name == "q1" and entry.basin_sample("c").name == "c"
    entry.samples["quench"] = sample("quench", "quench", 10)
    assert entry.basin_sample().name == "quench"
    with pytest.raises(InputError, match="no sample 'nope'"):
        entry.basin_sample("nope")
