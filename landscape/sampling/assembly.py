"""Protocol 2 as a Markov chain up the growth network: how often each cluster is assembled.

A run of protocol 2 (landscape.sampling.protocols) adds the bubbles one at a time into a
closed cell, each insertion followed by cooling from T0 to 0.  After each cooling the
bubbles form one or more pieces (connected by contacts).  The model takes those pieces as
the whole state of a run: a state is the multiset of pieces, each named by its contact
graph (its certificate): a catalogued cluster (composition and index) where the graph is
that of one, else a graph the catalogue does not hold (a floppy chain the cooling left
unrelaxed, say; written 2S1L:~ab12cd34), or a lone bubble.  A cooling of R = 0.1 is too
fast for every piece to reach a minimum, so the piece's graph, not the minimum its quench
would reach, is what the next insertion meets; and


    P_{k+1}(b) = sum_a sum_s w_s(a) P_k(a) T_s(a -> b),

where w_s is the chance that the next bubble is of species s (1 or 0 for a fixed order; the
share of that species among the bubbles still to come for a random one), and T_s(a -> b) is
estimated by running that one step (dynamics.insertion_steps) from state a's geometries in
the protocol's cell: a single piece at rest at a random place and angle (a catalogued
cluster at its catalogued geometry, another graph at one of the geometries earlier steps
ended with); several pieces where an earlier step left them (one of the whole
configurations kept for the state: put back at random, separate pieces drift together
under the attraction and the chain under-counts the runs that end in pieces); the bubble
inserted, all cooled; then
the contact graph of the end splits it into pieces, each named by its graph.  After the
last insertion the whole cell is quenched and classified, as a protocol run is.
Each (state, species) step has seeds of its own (SeedSequence(seed, spawn_key=state and
species)), so a prediction depends on its seed alone.  Errors: a parametric bootstrap
redraws every step's counts from its estimated probabilities and propagates them again.

Where probability goes besides the clusters: `fragmented` (the last quench leaves pieces),
`other` (the end is a minimum outside the catalogue, or not MS), `not_placed`
(no placement found), and `pruned` (states below `min_share` are not followed); together
with the clusters they add up to 1.  What the model leaves out: how and where in the cell
the pieces sit when the next bubble comes, their motion, and any memory of the cooling beyond
each piece's contact graph (and, for a graph the catalogue lacks, the geometries kept).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from landscape.errors import InputError
import hashlib

from landscape.identity.contacts import contact_matrices
from landscape.identity.labels import certificate
from landscape.model.composition import composition_name, species_array
from landscape.model.records import Catalog
from landscape.optimisation.classify import FRAGMENTED, KNOWN, Classifier
from landscape.parallel import map_tasks
from landscape.potentials.pair import Potential
from landscape.sampling.dynamics import insertion_steps
from landscape.sampling.protocols import check_time_step
from landscape.sampling.quench import box_side
from landscape.settings import InsertionSettings, check_seed

RUNS = 2000                # insertions per insertion step, shared among the states by their chance
MIN_RUNS = 20              # but at least this many from each state followed, for each species
BOOTSTRAP = 100            # redraws for the errors
MIN_SHARE = 1e-3           # states less likely than this are not followed (their share is `pruned`)
GEOMETRIES = 256           # geometries kept of each piece whose graph the catalogue lacks, and of each
                           # state of several pieces
# outcomes besides a state: the keys of a step's counts for the probability lost
FRAGMENTS, OTHER, NOT_PLACED = "fragmented", "other", "not_placed"


def piece_name(piece: tuple[int, int, str]) -> str:
    """'2S1L:3' for cluster 3 of 2S1L, '2S1L:~ab12cd34' for a graph the catalogue lacks (its
    certificate's digest); 'S' or 'L' for a lone bubble."""
    n_s, n_l, name = piece
    if n_s + n_l == 1:
        return "S" if n_s else "L"
    return f"{composition_name(n_s, n_l)}:{name}"


def state_name(state: tuple) -> str:
    return " + ".join(piece_name(p) for p in state)


@dataclass(frozen=True)
class StepTask:
    """`runs` insertions of a `new_species` bubble into the pieces of `state`."""

    state: tuple                    # ((n_S, n_L, name), ...) sorted
    geometry: np.ndarray            # (runs, 2n) the pieces' bubbles in each run, each piece in its own frame
    species: np.ndarray             # (n,)
    piece: np.ndarray               # (n,) which piece each bubble is in
    new_species: int                # 0 = S, 1 = L
    seeds: np.ndarray               # (runs,)
    side: float                     # the cell, sigma_LL
    settings: InsertionSettings
    potential: Potential
    names: dict                     # composition -> {certificate: cluster index} of the catalogue
    classifier: Classifier | None   # the last insertion's composition's (None before the last)


def run_step(task: StepTask) -> tuple[dict, dict]:
    """({outcome: runs}, {piece: geometries (G, 2n)}): an outcome is the state the step ended in
    (or, after the last insertion, the cluster index of the whole) or FRAGMENTS / OTHER /
    NOT_PLACED; the geometries are those of the pieces whose graph the catalogue lacks (at
    most GEOMETRIES each, in run order)."""
    p = task.settings
    potential = task.potential
    xs, ok = insertion_steps(task.seeds, task.geometry, task.species, task.piece, task.new_species,
                             *potential.tables(), potential.diameters, potential.r_inflection, task.side,
                             p.t0, p.rate, p.dt, p.gamma)
    out: dict = {}
    if np.any(~ok):
        out[NOT_PLACED] = int(np.count_nonzero(~ok))
    species = np.append(task.species, task.new_species)
    if task.classifier is not None:
        order = np.argsort(species, kind="stable")          # S first, as the catalogue's arrays are
        ends = xs[ok].reshape(-1, len(species), 2)[:, order].reshape(-1, 2 * len(species))
        qx, qu, qg = task.classifier.quench(ends, species[order])
        for outcome in task.classifier.classify_block(qx, qu, qg, species[order]):
            name = outcome.index if outcome.kind == KNOWN else FRAGMENTS if outcome.kind == FRAGMENTED else OTHER
            out[name] = out.get(name, 0) + 1
        return out, {}
    states, kept = states_of(xs[ok], species, task.names, potential)
    for state in states:
        out[state] = out.get(state, 0) + 1
    return out, kept


def states_of(xs: np.ndarray, species: np.ndarray, names: dict, potential) -> tuple[list, dict]:
    """The state of each configuration xs (M, 2n) of bubbles of `species` (n,): its pieces by
    the contact graph, as a sorted tuple of (n_S, n_L, name), name the catalogued cluster's
    index where the piece's graph is that of one (names: composition -> {certificate: index}),
    else '~' and the first 8 hex digits of the certificate's SHA-1; a lone bubble is '1'.
    Also {piece: geometries (G, 2n_piece), S first} of the pieces named by digest, at most
    GEOMETRIES each, in the order met.  The contacts and pieces of the whole block are found
    at once, and each distinct contact matrix is named once."""
    kept, memo, scenes, seen = {}, {}, {}, {}
    positions = xs.reshape(xs.shape[0], -1, 2)
    adjacency = contact_matrices(positions, species, potential)
    labels = _component_labels(adjacency)
    states = []
    for m in range(xs.shape[0]):
        graph = adjacency[m].tobytes()
        if graph not in seen:
            pieces, where = [], []
            for c in np.unique(labels[m]):
                members = np.nonzero(labels[m] == c)[0]
                members = members[np.argsort(species[members], kind="stable")]
                where.append(members)
                key = (int(np.count_nonzero(species[members] == 0)), int(np.count_nonzero(species[members] == 1)))
                if len(members) == 1:
                    pieces.append((key[0], key[1], "1"))
                    continue
                sub = adjacency[m][np.ix_(members, members)]
                memo_key = (sub.tobytes(), species[members].tobytes())
                if memo_key not in memo:
                    cert = certificate(sub, species[members])
                    index = names.get(key, {}).get(cert)
                    memo[memo_key] = str(index) if index is not None else "~" + hashlib.sha1(cert.encode()).hexdigest()[:8]
                pieces.append((key[0], key[1], memo[memo_key]))
            order = sorted(range(len(pieces)), key=lambda q: pieces[q])
            seen[graph] = (pieces, where, order)
        pieces, where, order = seen[graph]
        for piece, members in zip(pieces, where):
            if piece[2].startswith("~") and len(kept.setdefault(piece, [])) < GEOMETRIES:
                kept[piece].append(positions[m][members].ravel())
        state = tuple(pieces[q] for q in order)
        states.append(state)
        if len(state) > 1 and len(scenes.setdefault(state, [])) < GEOMETRIES:
            scenes[state].append(positions[m][np.concatenate([where[q] for q in order])].ravel())
    return states, {**{piece: np.array(g) for piece, g in kept.items()},
                    **{state: np.array(g) for state, g in scenes.items()}}


def _component_labels(adjacency: np.ndarray) -> np.ndarray:
    """The piece of every bubble of every configuration, shape (M, n): the smallest bubble index
    in its connected piece (each bubble takes the smallest label among its contacts until
    nothing changes; n rounds at most)."""
    M, n, _ = adjacency.shape
    reach = adjacency | np.eye(n, dtype=bool)
    labels = np.broadcast_to(np.arange(n), (M, n)).copy()
    for _ in range(n):
        new = np.where(reach, labels[:, None, :], n).min(axis=2)
        if np.array_equal(new, labels):
            break
        labels = new
    return labels


@dataclass
class Step:
    """From `state` by a bubble of `species`, taken with chance `weight`; counts: {outcome: runs}."""

    state: tuple
    species: int
    weight: float
    counts: dict


@dataclass
class Assembly:
    """The prediction of protocol 2 for one composition and insertion order.

    probability (K,): of the runs that end in a catalogued cluster, the share in each (as
    Sample.probability), with its bootstrap standard error stderr (K,); lost: shares of all
    runs that ended fragmented, other, not placed, or were pruned; through[j]: {state before
    the last insertion: share of cluster j+1's probability made from it}, largest first;
    levels: per insertion, the Steps taken."""

    composition: tuple[int, int]
    order: str
    runs: int
    seed: int
    probability: np.ndarray
    stderr: np.ndarray
    lost: dict
    through: list = field(default_factory=list)
    levels: list = field(default_factory=list)
    redraws: np.ndarray | None = None           # (bootstrap, K) the probabilities of each redraw

    def noise(self, classified: int, quantile: float = 0.95, seed: int = 0) -> float:
        """The `quantile` of the total variation between a sample of `classified` runs and this
        prediction that chance alone gives: a multinomial draw from `probability` against each
        bootstrap redraw (so both the sample's and the chain's own errors count)."""
        rng = np.random.default_rng(seed)
        p = self.probability
        return float(np.quantile([0.5 * np.abs(rng.multinomial(classified, p) / classified - q).sum()
                                  for q in self.redraws], quantile))

    @property
    def fragmented(self) -> float:
        return self.lost[FRAGMENTS]


def _weights(order: str, composition: tuple[int, int], placed: tuple[int, int], k: int) -> list[tuple[int, float]]:
    """(species, chance) of insertion k (0-based) after `placed` bubbles (n_S, n_L) are in."""
    if order != "RANDOM":
        return [(0 if order[k] == "S" else 1, 1.0)]
    left_s, left_l = composition[0] - placed[0], composition[1] - placed[1]
    return [(s, w / (left_s + left_l)) for s, w in ((0, left_s), (1, left_l)) if w > 0]


def _first(order: str, composition: tuple[int, int]) -> dict:
    """The states after the first bubble: a lone S or L, with their chances."""
    return {((1, 0, "1"),) if s == 0 else ((0, 1, "1"),): w for s, w in _weights(order, composition, (0, 0), 0)}


def _composition_of(state: tuple) -> tuple[int, int]:
    return (sum(p[0] for p in state), sum(p[1] for p in state))


def _geometry(catalog: Catalog, state: tuple, kept: dict, runs: int):
    """(x (runs, 2n), species (n,), piece (n,)) of a state's bubbles.  A state of several
    pieces starts where earlier steps left them: its kept whole configurations in turn, in
    the cell's coordinates (piece all -1).  A single piece in its own frame: a catalogued
    cluster at its catalogued geometry, a lone bubble at the origin, a graph the catalogue
    lacks at its kept geometries in turn."""
    if len(state) > 1:
        g = kept[state]
        species = np.concatenate([species_array(n_s, n_l) for n_s, n_l, _ in state]).astype(np.int64)
        return np.ascontiguousarray(g[np.arange(runs) % len(g)]), species, -np.ones(len(species), dtype=np.int64)
    xs, species, piece = [], [], []
    for q, (n_s, n_l, name) in enumerate(state):
        if n_s + n_l == 1:
            xs.append(np.zeros((runs, 2)))
        elif name.startswith("~"):
            g = kept[(n_s, n_l, name)]
            xs.append(g[np.arange(runs) % len(g)])
        else:
            xs.append(np.tile(catalog.entries[(n_s, n_l)].clusters[int(name) - 1].positions.ravel(), (runs, 1)))
        species.append(species_array(n_s, n_l))
        piece.append(np.full(n_s + n_l, q))
    return (np.ascontiguousarray(np.concatenate(xs, axis=1)), np.concatenate(species).astype(np.int64),
            np.concatenate(piece).astype(np.int64))


def certificate_names(catalog: Catalog, composition: tuple[int, int]) -> dict:
    """{composition: {certificate: cluster index}} for every composition of at least two bubbles
    within `composition`."""
    n_s, n_l = composition
    return {(a, b): {c.certificate: c.index for c in catalog.entries[(a, b)].clusters}
            for a in range(n_s + 1) for b in range(n_l + 1) if a + b >= 2}


def _bootstrap(first: dict, levels: list, K: int, redraws: int, rng: np.random.Generator) -> np.ndarray:
    """The chain's cluster probabilities, shape (redraws, K), with every step's counts redrawn
    (a multinomial of its runs over its outcomes) `redraws` times, all propagated at once as
    _propagate propagates the counts themselves."""
    level = {state: np.full(redraws, p) for state, p in first.items()}
    for steps in levels:
        nxt = {}
        for step in steps:
            outcomes = list(step.counts)
            n = np.array([step.counts[o] for o in outcomes], dtype=np.int64)
            draws = rng.multinomial(n.sum(), n / n.sum(), size=redraws)          # (redraws, outcomes)
            base = step.weight * level[step.state] / n.sum()
            for k, outcome in enumerate(outcomes):
                if outcome not in (FRAGMENTS, OTHER, NOT_PLACED):
                    nxt[outcome] = nxt.get(outcome, 0.0) + base * draws[:, k]
        level = nxt
    q = np.stack([level.get(j + 1, np.zeros(redraws)) for j in range(K)], axis=1) if redraws else np.zeros((0, K))
    total = q.sum(axis=1, keepdims=True)
    return np.divide(q, total, out=q.copy(), where=total > 0)


def _propagate(first: dict, levels: list) -> tuple[dict, dict, dict]:
    """The chain from first {state: chance}; levels [[Step, ...] per insertion], each step with
    its counts.  Returns (the last level {outcome: chance}, {state before the last insertion:
    {outcome: chance}}, lost {kind: chance}).  (The bootstrap propagates its redraws as arrays.)"""
    level, lost, last = dict(first), {FRAGMENTS: 0.0, OTHER: 0.0, NOT_PLACED: 0.0, "pruned": 0.0}, {}
    for steps in levels:
        nxt, last = {}, {}
        followed = {step.state for step in steps}
        lost["pruned"] += sum(p for state, p in level.items() if state not in followed)
        for step in steps:
            counts = step.counts
            total = sum(counts.values())
            for outcome, n in counts.items():
                chance = step.weight * level[step.state] * n / total
                if outcome in (FRAGMENTS, OTHER, NOT_PLACED):
                    lost[outcome] += chance
                else:
                    nxt[outcome] = nxt.get(outcome, 0.0) + chance
                    last.setdefault(step.state, {})
                    last[step.state][outcome] = last[step.state].get(outcome, 0.0) + chance
        level = nxt
    return level, last, lost


def predict_insertion(catalog: Catalog, composition: tuple[int, int], settings: InsertionSettings,
                      runs: int = RUNS, seed: int = 0, workers: int = 1,
                      bootstrap: int = BOOTSTRAP, min_share: float = MIN_SHARE) -> Assembly:
    """Protocol 2's probabilities for `composition` (n_S, n_L) in the insertion order of
    `settings` (a fixed order, or 'random'), in the cell protocol 2 uses for that composition.
    Each insertion step runs about `runs` insertions in all, shared among the (state, species)
    pairs by their chance, at least MIN_RUNS each (so the chain costs about what a protocol
    sample of `runs` runs does, and its likely states are the best measured).  Needs every
    smaller composition the order passes through in the catalogue."""
    check_seed(seed)
    check_time_step(catalog.potential, settings.dt)
    if not 1 <= runs <= 100_000:
        raise InputError(f"runs per insertion must be in [1, 100000], got {runs}")
    if not 0 <= min_share < 1:
        raise InputError(f"min_share must be in [0, 1), got {min_share}")
    n_s, n_l = composition
    N = n_s + n_l
    if composition not in catalog.entries:
        raise InputError(f"the catalogue has no composition {composition_name(n_s, n_l)}")
    order = settings.order.strip().upper()
    if order != "RANDOM" and sorted(order) != sorted("S" * n_s + "L" * n_l):
        raise InputError(f"insertion order {settings.order!r} does not match composition "
                         f"{composition_name(n_s, n_l)}")
    missing = [composition_name(a, b) for a in range(n_s + 1) for b in range(n_l + 1)
               if a + b >= 2 and (a, b) not in catalog.entries]
    if missing:
        raise InputError(f"the catalogue lacks {', '.join(missing)}, which protocol 2 can pass through on the "
                         f"way to {composition_name(n_s, n_l)}")
    potential = catalog.potential
    side = box_side(species_array(n_s, n_l), potential, settings.packing)
    names = certificate_names(catalog, composition)
    classifier = Classifier.for_entry(catalog.entries[composition], potential, catalog.settings)
    first = _first(order, composition)
    levels, kept = [], {}
    level = dict(first)
    for k in range(1, N):
        steps, tasks = [], []
        followed = [st for st in sorted(level, key=lambda st: (-level[st], st)) if level[st] >= min_share]
        mass = sum(level[st] for st in followed)
        for state in followed:
            placed = _composition_of(state)
            for s, w in _weights(order, composition, placed, k):
                n = max(MIN_RUNS, int(round(runs * w * level[state] / mass)))
                x, species, piece = _geometry(catalog, state, kept, n)
                digest = hashlib.sha1(repr((state, s, k)).encode()).digest()
                seeds = np.random.SeedSequence(seed, spawn_key=tuple(digest[:8])).generate_state(n)
                steps.append(Step(state, s, w, {}))
                tasks.append(StepTask(state, x, species, piece, s, seeds, side, settings, potential, names,
                                      classifier if k == N - 1 else None))
        for step, (counts, geometries) in zip(steps, map_tasks(run_step, tasks, workers)):
            step.counts = counts
            for piece_key, g in geometries.items():      # in task order: the same for any worker count
                have = kept.get(piece_key, np.zeros((0, g.shape[1])))
                kept[piece_key] = np.concatenate([have, g])[:GEOMETRIES]
        levels.append(steps)
        level = _propagate(level, [steps])[0]     # one insertion on from here
    final, last, lost = _propagate(first, levels)
    K = len(catalog.entries[composition].clusters)
    P = np.array([final.get(j + 1, 0.0) for j in range(K)])
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(n_s, n_l, 1 << 20)))
    redraws = _bootstrap(first, levels, K, bootstrap, rng)
    stderr = np.std(redraws, axis=0, ddof=1) if bootstrap > 1 else np.zeros(K)
    through = []
    for j in range(K):
        made = {state_name(state): chance[j + 1] / P[j] for state, chance in last.items() if chance.get(j + 1)}
        through.append(dict(sorted(made.items(), key=lambda kv: -kv[1])))
    probability = P / P.sum() if P.sum() > 0 else P
    return Assembly(composition, "random" if order == "RANDOM" else order, runs, seed, probability, stderr,
                    lost, through, levels, redraws)



def predict_sample(catalog: Catalog, entry, sample, t0: float | None = None, rate: float | None = None,
                   runs: int = RUNS, seed: int = 0, workers: int = 1) -> Assembly:
    """The chain for a stored protocol-2 sample of `entry`, with the sample's own settings
    (order, T0, R, time step, friction, packing; t0 and rate override its T0 and R)."""
    if sample.protocol != "insertion":
        raise InputError(f"sample {sample.name!r} is a {sample.protocol} sample; the assembly chain predicts "
                         f"protocol 2 (insertion) samples")
    known = {k: sample.parameters[k] for k in ("t0", "rate", "dt", "gamma", "packing") if k in sample.parameters}
    known.update({k: v for k, v in (("t0", t0), ("rate", rate)) if v is not None})
    settings = InsertionSettings(order=sample.parameters.get("order", "random"), **known)
    return predict_insertion(catalog, (entry.n_s, entry.n_l), settings, runs=runs, seed=seed, workers=workers)


@dataclass
class LevelCheck:
    """The model's states after insertion k against the protocol's own runs stopped there."""

    insertion: int                  # 1-based: bubbles in the cell
    total_variation: float          # between the two state distributions
    noise: float                    # the 95 % quantile of the total variation two samples of these sizes
                                    # of the model's distribution give
    states: list                    # (state name, protocol share, model share), largest difference first


def check_levels(catalog: Catalog, assembly_: Assembly, settings: InsertionSettings, runs: int = 1000,
                 seed: int = 0) -> list[LevelCheck]:
    """Run protocol 2 itself (the same order and settings; a random order draws one per run)
    stopped after each insertion but the last, classify every run's state as the model does, and
    hold the two distributions side by side: where the chain departs from the protocol, and
    through which states."""
    from landscape.sampling.dynamics import insertion_runs
    from landscape.sampling.protocols import run_seeds
    n_s, n_l = assembly_.composition
    potential = catalog.potential
    side = box_side(species_array(n_s, n_l), potential, settings.packing)
    names = certificate_names(catalog, assembly_.composition)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1 << 21,)))
    full = species_array(n_s, n_l)
    orders = (np.array([rng.permutation(full) for _ in range(runs)]) if assembly_.order == "random"
              else np.tile([0 if c == "S" else 1 for c in assembly_.order], (runs, 1)))
    seeds = run_seeds(seed, runs)
    first = _first(assembly_.order.upper(), assembly_.composition)
    out = []
    for k in range(2, n_s + n_l):
        xs, ok = insertion_runs(seeds, np.ascontiguousarray(orders[:, :k]), *potential.tables(), potential.diameters,
                                side, settings.t0, settings.rate, settings.dt, settings.gamma)
        protocol: dict = {}
        for row in np.nonzero(ok)[0]:
            species = np.sort(orders[row, :k])      # insertion_runs returns the bubbles S first
            state = states_of(xs[row:row + 1], species, names, potential)[0][0]
            protocol[state] = protocol.get(state, 0) + 1
        measured = sum(protocol.values())
        model = _propagate(first, assembly_.levels[:k - 1])[0]
        mass = sum(model.values())
        met = set(protocol) | set(model)
        diff = {st: protocol.get(st, 0) / measured - model.get(st, 0.0) / mass for st in met}
        tv = 0.5 * sum(abs(d) for d in diff.values())
        p = np.array([model.get(st, 0.0) / mass for st in met])
        noise = np.quantile([0.5 * np.abs(rng.multinomial(measured, p) / measured
                                          - rng.multinomial(assembly_.runs, p) / assembly_.runs).sum()
                             for _ in range(200)], 0.95)
        rows = sorted(met, key=lambda st: -abs(diff[st]))
        out.append(LevelCheck(k, float(tv), float(noise),
                              [(state_name(st) if st != OTHER else OTHER, protocol.get(st, 0) / measured,
                                model.get(st, 0.0) / mass) for st in rows]))
    return out
