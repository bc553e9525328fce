"""One validated frozen dataclass per process, with the only default of each setting."""
import dataclasses
import math

import numpy as np
import pytest

from landscape.errors import InputError
from landscape.settings import (CoolingSettings, GrowthSettings, HoppingSettings, SurveySettings, InsertionSettings,
                                MinimiserSettings, QuenchSettings, check_seed)

ALL = [MinimiserSettings, GrowthSettings, HoppingSettings, SurveySettings, QuenchSettings, CoolingSettings,
       InsertionSettings]


@pytest.mark.parametrize("kind", ALL)
def test_round_trip_and_frozen(kind):
    s = kind()
    assert kind.from_dict(s.as_dict()) == s
    assert kind.from_dict(dict(s.as_dict(), unknown_key=1)) == s
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(s, dataclasses.fields(kind)[0].name, 1)


def test_growth_minimiser_is_the_minimiser_default():
    assert GrowthSettings().minimiser == MinimiserSettings()


@pytest.mark.parametrize("kind,field", [(k, f.name) for k in ALL for f in dataclasses.fields(k)
                                        if f.type in ("float", "int")])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 1e300, -1e300])
def test_non_finite_and_huge_values_are_refused(kind, field, bad):
    with pytest.raises(InputError, match=field):
        kind(**{field: bad})


def test_messages_name_the_range_and_option():
    with pytest.raises(InputError, match=r"rate \(--rate\) must be in \[0.0001, 1\]"):
        CoolingSettings(rate=5)
    with pytest.raises(InputError, match="--swap"):
        HoppingSettings(swap_probability=2)
    with pytest.raises(InputError, match="boundary"):
        CoolingSettings(boundary="periodic")
    with pytest.raises(InputError, match="order"):
        InsertionSettings(order="LLX")
    with pytest.raises(InputError, match="exceeds 1e9"):
        HoppingSettings(steps=10**8, chains=100)
    with pytest.raises(InputError, match=r"perturbations \(--perturbations\) must be an integer"):
        SurveySettings(perturbations=2.5)
    with pytest.raises(InputError, match="--perturbation-step"):
        SurveySettings(perturbation_step=0)
    with pytest.raises(InputError, match="--perturbation-pull"):
        SurveySettings(perturbation_pull=float("nan"))
    for bad in ((0.6, float("nan")), (0.0,), (-1.0,), (6.0,), (float("inf"),), tuple([0.5] * 17)):
        with pytest.raises(InputError, match="--mode-amplitudes"):
            SurveySettings(mode_amplitudes=bad)


def test_mode_amplitudes_follow_the_well():
    from landscape.potentials.pair import well_width
    s = SurveySettings(mode_amplitudes=[0.6, 1.2])
    assert s.mode_amplitudes == (0.6, 1.2)
    assert s.mode_amplitudes_for(well_width(12, 6)) == (0.6, 1.2)
    scale = well_width(30, 50) / well_width(12, 6)
    assert np.allclose(s.mode_amplitudes_for(well_width(30, 50)), (0.6 * scale, 1.2 * scale))
    assert SurveySettings(mode_amplitudes=()).mode_amplitudes_for(well_width(30, 50)) == ()


@pytest.mark.parametrize("seed", [-1, 2**63, 2**70, 1.5, "3", True])
def test_bad_seeds(seed):
    with pytest.raises(InputError, match="seed"):
        check_seed(seed)


def test_cli_defaults_are_the_dataclass_defaults():
    from landscape.cli import build_parser
    args = build_parser(["complete"]).parse_args(["complete", "x.h5"])
    h, s = HoppingSettings(), SurveySettings()
    assert (args.chains, args.step_size, args.temperature, args.swap, args.pull, args.seed) == \
        (h.chains, h.step_size, h.temperature, h.swap_probability, h.pull, h.seed)
    # the budget: from --effort unless --steps / --quenches fix it
    assert (args.effort, args.steps, args.quenches, args.packing) == (s.effort, s.steps, s.quenches, s.packing)
    assert (args.perturbations, args.perturbation_step, args.perturbation_pull) == \
        (s.perturbations, s.perturbation_step, s.perturbation_pull)
    assert args.newton_from == s.newton_from and args.mode_amplitudes == s.mode_amplitudes
    for text, amplitudes in (("0", ()), ("none", ()), ("0.5,1", (0.5, 1.0))):
        assert build_parser(["complete"]).parse_args(["complete", "x.h5", "--mode-amplitudes", text]) \
            .mode_amplitudes == amplitudes


def test_connect_lengths_follow_the_well():
    from landscape.potentials.pair import Potential
    from landscape.settings import ConnectSettings
    s = ConnectSettings()
    assert s.for_well(Potential(12, 6).well_width()) == s          # the reference well: unchanged
    w = Potential(30, 50).well_width()
    scaled = s.for_well(w)
    ratio = w / Potential(12, 6).well_width()
    for name in ConnectSettings.LENGTHS:
        assert math.isclose(getattr(scaled, name), getattr(s, name) * ratio)
    assert scaled.max_iterations == round(s.max_iterations / ratio) > s.max_iterations
    assert (scaled.perturbations, scaled.images, scaled.seed) == (s.perturbations, s.images, s.seed)


def test_child_rng_is_the_spawned_stream_without_spawning_the_others():
    from landscape.settings import child_rng
    for seed, k, n in [(0, 0, 1), (7, 42, 100), (2**63 - 1, 999, 1000)]:
        spawned = np.random.default_rng(np.random.SeedSequence(seed).spawn(n)[k])
        assert np.array_equal(child_rng(seed, k).integers(0, 2**62, 8), spawned.integers(0, 2**62, 8))
