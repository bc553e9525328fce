"""Every tunable number of the package: one frozen, validated dataclass per process.

Each class holds the only default of each of its fields and checks every value
when it is made, so a bad value is refused where it enters (the CLI, a script,
or a catalogue file) with one line naming the field and its allowed range.
The classes are written into catalogue files (as attributes or JSON) and read
back as the same class with `from_dict`.

    MinimiserSettings   the tight minimisation (L-BFGS + Newton) and the MS test
    GrowthSettings      the growth, which also fixes the minimiser and the
                        same-minimum rule of its catalogue: sampling and the
                        completeness check minimise with the catalogue's values
    HoppingSettings     basin hopping (the completeness check and its sample)
    QuenchSettings      the random-quench sample
    CoolingSettings     protocol 1 (Langevin cooling)
    InsertionSettings   protocol 2 (one-by-one insertion)

Units: eps_LL, sigma_LL, mass 1, k_B = 1; time in sqrt(m sigma_LL^2 / eps_LL).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from dataclasses import asdict, dataclass, fields

from landscape.errors import InputError
from landscape.potentials.pair import well_width

SEED_MAX = 2**63 - 1       # seeds are stored as HDF5 int64 attributes

# Lengths that follow the well (the connect settings, the survey's mode displacements) are given
# for the (12,6) well, 0.2445 sigma_LL from V = 0 to the inflection, and scaled by
# well_scale to the potential's: a step that suits (12,6) breaks a (30,50) contact
# (0.057 sigma_LL) outright.
REFERENCE_WELL = well_width(12, 6)


def well_scale(width: float) -> float:
    """width / REFERENCE_WELL: 1.0 exactly for a (12,6) well."""
    return width / REFERENCE_WELL


def _number(owner: str, name: str, value, low: float, high: float, low_open: bool = False,
            integer: bool = False, option: str | None = None):
    """Refuse NaN, infinity, a value outside [low, high] ((low, high] with low_open), or a
    non-integer where an integer is required; the message names the setting, its
    command-line option and its range."""
    label = f"{name} (--{option or name.replace('_', '-')})"
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{owner} {label} must be {kind}, got {value!r}")
    if integer and isinstance(value, float) and not value.is_integer():
        raise InputError(f"{owner} {label} must be {kind}, got {value!r}")
    if not math.isfinite(value):
        raise InputError(f"{owner} {label} must be finite, got {value!r}")
    left = "(" if low_open else "["
    if value < low or (low_open and value == low) or value > high:
        raise InputError(f"{owner} {label} must be in {left}{low:g}, {high:g}], got {value!r}")


def check_seed(seed) -> int:
    """A seed: an integer in [0, 2^63 - 1]."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= SEED_MAX:
        raise InputError(f"seed must be an integer in [0, 2^63 - 1], got {seed!r}")
    return seed


def child_rng(seed: int, k: int) -> np.random.Generator:
    """The k-th independent random stream of `seed`: the stream SeedSequence(seed).spawn(K)[k]
    gives for any K > k, made without spawning the K - 1 others (a sample of 10^9 runs has
    2 million blocks)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(k,)))


class _Settings:
    """as_dict / from_dict shared by every settings class."""

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict):
        """The dataclass from a stored dict; unknown keys are ignored, missing ones take defaults."""
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in values.items() if k in names})


@dataclass(frozen=True)
class MinimiserSettings(_Settings):
    """L-BFGS + Newton to max|grad| < gradient_tol, and the MS test's zero-mode tolerance."""

    gradient_tol: float = 1e-10          # eps_LL / sigma_LL
    zero_tol: float = 1e-8               # |lambda| <= zero_tol * lambda_max is a zero mode
    max_iterations: int = 10000          # L-BFGS iterations per minimisation
    max_step: float = 0.1                # largest bubble displacement per step, sigma_LL
    newton_from: float = 1e-6            # L-BFGS hands over to Newton below this max|grad|, eps_LL / sigma_LL

    def __post_init__(self):
        _number("minimiser", "gradient_tol", self.gradient_tol, 0.0, 1e-3, low_open=True)
        _number("minimiser", "zero_tol", self.zero_tol, 1e-12, 1e-4)
        _number("minimiser", "max_iterations", self.max_iterations, 1, 10**7, integer=True)
        _number("minimiser", "max_step", self.max_step, 0.0, 1.0, low_open=True)
        _number("minimiser", "newton_from", self.newton_from, 1e-8, 0.1)


_MIN = MinimiserSettings()


# the options each sampling protocol takes (landscape.sampling.run refuses every other one)
SAMPLING_OPTIONS = {"quench": ("packing", "pull"),
                    "basin-hopping": ("pull",),
                    "cooling": ("t0", "rate", "dt", "gamma", "packing", "boundary"),
                    "insertion": ("t0", "rate", "dt", "gamma", "packing", "order"),
                    "equilibrium": ("temperature", "chains", "dt", "gamma", "container_margin", "replicas", "t_max")}
MIN_CLASSIFIED = 0.01    # a sample is refused below this fraction of classified runs
BASIN_SAMPLE = "quench"  # the sample whose probabilities stand for the basin volumes (the shipped files' name)
NMAX_DEFAULT = 7     # a build's largest size when none is asked for
CHECK_FROM_N = 8     # growth alone misses clusters from N = 7 on; from 8 a build checks each size by default


@dataclass(frozen=True)
class GrowthSettings(_Settings):
    """Every numerical choice of the growth; all recorded in the catalogue (growth_* attributes).

    The minimiser fields and the same-minimum tolerances are the catalogue's: every
    process that minimises against a catalogue takes them from here."""

    overlap_factor: float = 0.9        # site rejected if closer than this * r_m to a bubble
    single_directions: int = 6         # single-contact sites per bubble
    gradient_tol: float = _MIN.gradient_tol
    zero_tol: float = _MIN.zero_tol
    max_iterations: int = _MIN.max_iterations
    max_step: float = _MIN.max_step
    energy_tol: float = 1e-7           # same minimum: |dU| below this (eps_LL) ...
    geometry_tol: float = 1e-5         # ... and sorted pair distances within this (sigma_LL)

    def __post_init__(self):
        _number("growth", "overlap_factor", self.overlap_factor, 0.0, 1.0, low_open=True)
        _number("growth", "single_directions", self.single_directions, 0, 360, integer=True)
        _number("growth", "energy_tol", self.energy_tol, 0.0, 1e-2, low_open=True)
        _number("growth", "geometry_tol", self.geometry_tol, 0.0, 1e-1, low_open=True)
        self.minimiser  # validates the minimiser fields

    @property
    def minimiser(self) -> MinimiserSettings:
        return MinimiserSettings(self.gradient_tol, self.zero_tol, self.max_iterations, self.max_step)


@dataclass(frozen=True)
class HoppingSettings(_Settings):
    """Basin hopping: `chains` independent chains of `steps` steps per composition."""

    steps: int = 2000                # steps per chain
    chains: int = 4                  # independent chains per composition
    step_size: float = 0.35          # std of the Gaussian displacement, sigma_LL
    temperature: float = 0.3         # Metropolis temperature, eps_LL
    swap_probability: float = 0.1    # probability of an S<->L swap move instead
    pull: float = 0.02               # centroid pull before the tight minimisation, eps_LL/sigma_LL^2; 0 = none
    seed: int = 0

    def __post_init__(self):
        _number("basin hopping", "steps", self.steps, 1, 10**8, integer=True)
        _number("basin hopping", "chains", self.chains, 1, 4096, integer=True)
        if self.steps * self.chains > 10**9:
            raise InputError(f"basin hopping: steps x chains = {self.steps * self.chains} exceeds 1e9 "
                             "(the visit record alone would not fit in memory)")
        _number("basin hopping", "step_size", self.step_size, 0.0, 5.0, low_open=True)
        _number("basin hopping", "temperature", self.temperature, 0.0, 10.0, low_open=True)
        _number("basin hopping", "swap_probability", self.swap_probability, 0.0, 1.0, option="swap")
        _number("basin hopping", "pull", self.pull, 0.0, 10.0)
        check_seed(self.seed)


@dataclass(frozen=True)
class SurveySettings(_Settings):
    """The completeness check's budget and its second and third searches.

    Basin hopping and the random quenches get `effort` trials per minimum catalogued in the
    composition (at least MIN_TRIALS): basin hopping ceil(effort x minima / chains) steps per
    chain, and as many random quenches, from uniform starts at area fraction `packing` (the
    quench protocol; the pull is the basin hopping's).  `steps` or `quenches` set fix that
    search's budget instead (quenches = 0: no second search).  The neighbourhood survey
    (enumerate.neighbourhood) displaces every catalogued minimum `perturbations` times by
    Gaussians of std `perturbation_step` (sigma_LL), and every new minimum in turn
    (perturbations = 0: no third search); its copies descend with centroid pull
    `perturbation_pull` (default none: with the chains' pull the survey misses some minima
    beside catalogued ones that it reaches without; benchmarks/survey_outcomes.py).  Every trial
    of the three searches minimises with the catalogue's minimiser except that L-BFGS hands
    over to Newton at max|grad| < `newton_from` (the catalogue's: 1e-6): the check only has
    to find minima, each is polished to the catalogue's gradient tolerance and MS-tested as
    before, and Newton from 1e-2 reaches the minimum the catalogue's minimiser reaches
    (benchmarks/newton_from.py).

    The survey also displaces each minimum along each of its 2N - 3 normal modes (the
    eigenvectors of its Hessian off the rigid-body modes), both ways, by each of
    `mode_amplitudes` (the length of the whole displacement, sigma_LL, for the (12,6) well;
    mode_amplitudes_for scales them to the potential's well as ConnectSettings.for_well does;
    empty: no mode displacements).  These starts are the same for every seed."""

    effort: float = 6.0
    steps: int | None = None
    quenches: int | None = None
    packing: float = 0.3
    perturbations: int = 30
    perturbation_step: float = 0.2
    perturbation_pull: float = 0.0   # eps_LL / sigma_LL^2
    newton_from: float = 1e-2
    mode_amplitudes: tuple = (0.9,)       # sigma_LL, for the (12,6) well

    MIN_TRIALS = 500

    def __post_init__(self):
        _number("completeness", "effort", self.effort, 0.0, 1e6, low_open=True)
        amplitudes = self.mode_amplitudes
        if isinstance(amplitudes, (int, float)):
            amplitudes = (amplitudes,)
        object.__setattr__(self, "mode_amplitudes", tuple(amplitudes))
        if len(self.mode_amplitudes) > 16:
            raise InputError(f"completeness mode_amplitudes (--mode-amplitudes) takes at most 16 amplitudes, "
                             f"got {len(self.mode_amplitudes)}")
        for a in self.mode_amplitudes:
            _number("completeness", "mode_amplitudes", a, 0.0, 5.0, low_open=True)
        if self.steps is not None:
            _number("completeness", "steps", self.steps, 1, 10**8, integer=True)
        if self.quenches is not None:
            _number("completeness", "quenches", self.quenches, 0, 10**8, integer=True)
        _number("completeness", "packing", self.packing, 0.0, 0.89, low_open=True)
        _number("completeness", "perturbations", self.perturbations, 0, 10**4, integer=True)
        _number("completeness", "perturbation_step", self.perturbation_step, 0.0, 2.0, low_open=True)
        _number("completeness", "perturbation_pull", self.perturbation_pull, 0.0, 10.0)
        _number("completeness", "newton_from", self.newton_from, 1e-8, 0.1)

    def steps_for(self, minima: int, chains: int) -> int:
        """Basin-hopping steps per chain for a composition of `minima` catalogued minima."""
        if self.steps is not None:
            return self.steps
        return -(-max(self.MIN_TRIALS, math.ceil(self.effort * minima)) // chains)

    def quenches_for(self, minima: int) -> int:
        if self.quenches is not None:
            return self.quenches
        return max(self.MIN_TRIALS, math.ceil(self.effort * minima))

    def mode_amplitudes_for(self, width: float) -> tuple:
        """The mode displacements' lengths for a potential of well width `width` (sigma_LL):
        mode_amplitudes x well_scale(width), exactly mode_amplitudes for a (12,6) well."""
        scale = well_scale(width)
        return self.mode_amplitudes if scale == 1.0 else tuple(a * scale for a in self.mode_amplitudes)


PACKING_RANGE = (0.0, 0.89)   # above ~0.9 random non-overlapping placement fails


# the largest N whose contact graphs `clusters certify` enumerates (enumerate.contact_graphs)
CERTIFY_NMAX = 8


@dataclass(frozen=True)
class CertifySettings(_Settings):
    """`clusters certify`: every candidate contact graph (enumerate.contact_graphs) drawn from
    `embeddings` random starts (half built bubble by bubble along the graph, half uniform in a
    disc of radius 0.6 sqrt(N) sigma_LL, enumerate.certify; seeds from `seed`, the composition and the candidate's place in label order), each start fitted to
    the graph (landscape.optimisation.embed: contacts at r_m, non-contacts at least `apart`
    times the contact distance r_infl; at most `embed_iterations` steps), then relaxed with
    the catalogue's minimiser and classified.  `block` candidates make one task of the
    parallel seam.  nmax: the largest N enumerated when no size is named."""

    embeddings: int = 16
    seed: int = 0
    apart: float = 1.05
    embed_iterations: int = 3000
    block: int = 250
    nmax: int = 7

    def __post_init__(self):
        _number("certify", "embeddings", self.embeddings, 1, 10_000, integer=True)
        check_seed(self.seed)
        _number("certify", "apart", self.apart, 1.0, 2.0)
        _number("certify", "embed_iterations", self.embed_iterations, 1, 10**7, integer=True)
        _number("certify", "block", self.block, 1, 10**6, integer=True)
        _number("certify", "nmax", self.nmax, 1, CERTIFY_NMAX, integer=True)


@dataclass(frozen=True)
class QuenchSettings(_Settings):
    """Uniform random starts in a square box at area fraction `packing`, then the minimisation."""

    packing: float = 0.3             # area fraction of the box covered by the bubbles
    pull: float = 0.02               # centroid pull during a first descent, eps_LL/sigma_LL^2; 0 = none

    def __post_init__(self):
        _number("quench", "packing", self.packing, *PACKING_RANGE, low_open=True)
        _number("quench", "pull", self.pull, 0.0, 10.0)


@dataclass(frozen=True)
class LangevinSettings(_Settings):
    """What protocols 1 and 2 share: BAOAB Langevin cooled linearly from t0 to 0 at `rate`."""

    t0: float = 0.2                  # initial temperature, eps_LL / k_B
    rate: float = 0.1                # cooling rate R, temperature per unit time
    dt: float = 0.005                # time step
    gamma: float = 1.0               # Langevin friction
    packing: float = 0.3             # area fraction of the cell

    def __post_init__(self):
        owner = type(self).__name__.replace("Settings", "").lower()
        _number(owner, "t0", self.t0, 0.0, 10.0, low_open=True)
        _number(owner, "rate", self.rate, 1e-4, 1.0)
        _number(owner, "dt", self.dt, 0.0, 0.05, low_open=True)
        _number(owner, "gamma", self.gamma, 0.0, 100.0)
        _number(owner, "packing", self.packing, *PACKING_RANGE, low_open=True)


@dataclass(frozen=True)
class CoolingSettings(LangevinSettings):
    """Protocol 1: open boundaries (the cell only sets the initial spread) or closed walls."""

    boundary: str = "open"

    def __post_init__(self):
        super().__post_init__()
        if self.boundary not in ("open", "closed"):
            raise InputError(f"cooling boundary must be open or closed, got {self.boundary!r}")


@dataclass(frozen=True)
class InsertionSettings(LangevinSettings):
    """Protocol 2: one bubble at a time in `order` (e.g. LLLSSS, or 'random'), closed cell."""

    order: str = "random"

    def __post_init__(self):
        super().__post_init__()
        text = self.order.strip()
        if text.lower() != "random" and (not text or set(text.upper()) - {"S", "L"}):
            raise InputError(f"insertion order must be a string of S and L (e.g. LLLSSS) or 'random', "
                             f"got {self.order!r}")


@dataclass(frozen=True)
class ConnectSettings(_Settings):
    """The transition-state search of a composition (landscape.transitions.search).

    From every catalogued minimum, eigenvector following starts along every non-trivial Hessian
    mode in both directions, plus `perturbations` starts per minimum from a Gaussian displacement
    (std `perturbation_size`) along a random direction, plus (with `walks`) one floppy walk per
    contact (landscape.transitions.floppy: the contact broken, the cluster moved along the one floppy mode
    left until another contact forms, eigenvector following from the walk's highest point); then
    double-ended searches between components of the network that are still apart."""

    perturbations: int = 2           # random starts per minimum
    perturbation_size: float = 0.15  # sigma_LL
    push: float = 0.02               # first displacement along the followed mode, sigma_LL
    trust: float = 0.05              # initial trust radius (largest bubble step), sigma_LL
    trust_max: float = 0.2           # sigma_LL
    max_iterations: int = 500        # eigenvector-following steps per search
    descent_step: float = 0.01       # step off the TS along +/- its negative mode, sigma_LL
    check_step: float = 0.003        # the same with a smaller step: both must end alike
    descent_max_step: float = 0.02   # largest bubble step of the descents, sigma_LL
    walks: bool = True               # floppy walks, one per contact of every minimum
    walk_step: float = 0.05          # largest bubble step along the floppy mode, sigma_LL
    walk_steps: int = 400            # most steps of one walk
    images: int = 16                 # images of a double-ended (nudged elastic band) search
    pairs: int = 3                   # double-ended pairs tried per unconnected component
    seed: int = 0

    # The lengths above are for the (12,6) well; for_well scales them (well_scale), and the
    # iteration budget inversely, to the potential's well.
    LENGTHS = ("perturbation_size", "push", "trust", "trust_max", "descent_step", "check_step",
               "descent_max_step", "walk_step")

    def for_well(self, width: float) -> "ConnectSettings":
        """These settings with every length scaled by well_scale(width) (exactly these
        settings for a (12,6) well) and max_iterations by its inverse."""
        scale = well_scale(width)
        if scale == 1.0:
            return self
        changes = {k: getattr(self, k) * scale for k in self.LENGTHS}
        return dataclasses.replace(self, max_iterations=int(round(self.max_iterations / scale)), **changes)

    def __post_init__(self):
        _number("connect", "perturbations", self.perturbations, 0, 10**4, integer=True)
        _number("connect", "perturbation_size", self.perturbation_size, 0.0, 1.0, low_open=True)
        _number("connect", "push", self.push, 0.0, 0.5, low_open=True)
        _number("connect", "trust", self.trust, 0.0, 0.5, low_open=True)
        _number("connect", "trust_max", self.trust_max, self.trust, 1.0)
        _number("connect", "max_iterations", self.max_iterations, 1, 10**5, integer=True)
        _number("connect", "descent_step", self.descent_step, 1e-4, 0.1)
        _number("connect", "check_step", self.check_step, 1e-4, 0.1)
        _number("connect", "descent_max_step", self.descent_max_step, 1e-3, 0.5)
        _number("connect", "walk_step", self.walk_step, 1e-4, 0.5)
        _number("connect", "walk_steps", self.walk_steps, 1, 10**5, integer=True)
        _number("connect", "images", self.images, 3, 200, integer=True)
        _number("connect", "pairs", self.pairs, 0, 100, integer=True)
        check_seed(self.seed)


@dataclass(frozen=True)
class EquilibriumSettings(_Settings):
    """The equilibrium check: constant-temperature BAOAB Langevin chains (or replica-exchange ladders)
    in a container about the centre of mass (harmonic walls at the widest catalogued minimum's
    radius plus `container_margin`, so an evaporated bubble comes back while a bound cluster moves freely),
    each started from the global minimum, burnt in, then quenched every `interval` steps to
    classify the basin visited."""

    temperature: float = 0.1         # k_B T, eps_LL
    chains: int = 4                  # independent trajectories
    interval: int = 200              # MD steps between quenches
    burn_in: int = 2000              # MD steps before the first quench
    batches: int = 10                # batches per chain for the error of the batch means
    max_burn_rounds: int = 10**6     # replica exchange: burn-in ends once every walker has been at the top
    dt: float = 0.005
    gamma: float = 1.0
    container_margin: float = 1.0    # container radius beyond the widest catalogued minimum, sigma_LL
    replicas: int = 1                # > 1: replica exchange over a geometric ladder temperature .. t_max
    t_max: float = 0.5               # the ladder's top, k_B T in eps_LL

    def __post_init__(self):
        _number("equilibrium", "temperature", self.temperature, 0.0, 2.0, low_open=True)
        _number("equilibrium", "replicas", self.replicas, 1, 64, integer=True)
        _number("equilibrium", "t_max", self.t_max, 0.0, 2.0, low_open=True)
        if self.replicas > 1 and not self.t_max > self.temperature:
            raise InputError(f"equilibrium t_max (--t-max) must be above the temperature {self.temperature:g} "
                             f"for a replica ladder, got {self.t_max:g}")
        _number("equilibrium", "chains", self.chains, 1, 4096, integer=True)
        _number("equilibrium", "interval", self.interval, 1, 10**6, integer=True)
        _number("equilibrium", "burn_in", self.burn_in, 0, 10**8, integer=True)
        _number("equilibrium", "batches", self.batches, 1, 1000, integer=True)
        _number("equilibrium", "max_burn_rounds", self.max_burn_rounds, 1, 10**8, integer=True)
        _number("equilibrium", "dt", self.dt, 0.0, 0.05, low_open=True)
        _number("equilibrium", "gamma", self.gamma, 0.0, 100.0)
        _number("equilibrium", "container_margin", self.container_margin, 0.0, 100.0, low_open=True)
