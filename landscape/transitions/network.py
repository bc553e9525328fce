"""The rearrangement network of a composition: clusters joined by transition states.

`rearrangement_network(entry)` is an nx.MultiGraph: one node per cluster (index; its variants
belong to it), with attributes energy, energy_per_bubble, class and, for each stored sample,
probability; one edge per transition state joining two catalogued minima, with the TS energy,
the barrier from each side (TS energy minus the energy of that side's minimum, variant
included), degenerate (both ends the same minimum: a self-loop), and the rearrangement (the
contacts that break and form).  Transition states that end fragmented or not MS are not edges.

Lowest-barrier (minimax) paths follow the minimum spanning tree with TS energies as weights:
its path between two clusters has the lowest highest-TS of all paths.
"""
from __future__ import annotations

import networkx as nx

from landscape.model.records import MINIMUM, CompositionEntry
from landscape.errors import InputError


def rearrangement_type(ts) -> str:
    """A name for what the TS does: how many contacts break and form."""
    b, m = len(ts.broken), len(ts.made)
    if b == 1 and m == 1:
        return "switch (one contact breaks, one forms)"
    if b == 1 and m == 0:
        return "opening (one contact breaks)"
    if b == 0 and m == 1:
        return "closing (one contact forms)"
    if b == m == 0:
        return "no contact change"
    return f"{b} break, {m} form"


def rearrangement_network(entry: CompositionEntry, transition_states: list | None = None) -> nx.MultiGraph:
    """The network of the entry's clusters through its transition states (or those given)."""
    g = nx.MultiGraph(composition=entry.name)
    for c in entry.clusters:
        g.add_node(c.index, energy=c.energy, energy_per_bubble=c.energy_per_bubble, klass=c.contact_class,
                   **{f"p_{name}": float(s.probability[c.index - 1]) for name, s in entry.samples.items()})
    tss = entry.transition_states if transition_states is None else transition_states
    for k, ts in enumerate(tss, start=1):
        a, b = ts.ends
        if a.kind != MINIMUM or b.kind != MINIMUM:
            continue
        g.add_edge(a.index, b.index, key=k, ts=k, energy=ts.energy, barrier={a.index: ts.barrier_from(0),
                   b.index: ts.barrier_from(1)}, degenerate=ts.degenerate, rearrangement=rearrangement_type(ts))
    return g


def lowest_ts_graph(g: nx.MultiGraph) -> nx.Graph:
    simple = nx.Graph()
    simple.add_nodes_from(g.nodes(data=True))
    for u, v, d in g.edges(data=True):
        if u != v and (not simple.has_edge(u, v) or d["energy"] < simple[u][v]["energy"]):
            simple.add_edge(u, v, energy=d["energy"], ts=d["ts"])
    return simple


def lowest_barrier_path(entry: CompositionEntry, start: int, end: int) -> list[tuple]:
    """The minimax path from cluster `start` to `end`: [(cluster, None), (cluster, ts), ...]
    where ts is the 1-based number of the TS crossed to reach that cluster."""
    g = rearrangement_network(entry)
    for i in (start, end):
        if i not in g:
            raise InputError(f"{entry.name} has clusters 1..{len(entry.clusters)}, not {i}")
    if start == end:
        raise InputError("--from and --to name the same cluster")
    tree = nx.minimum_spanning_tree(lowest_ts_graph(g), weight="energy")
    try:
        nodes = nx.shortest_path(tree, start, end)
    except nx.NetworkXNoPath:
        raise InputError(f"clusters {start} and {end} of {entry.name} are not connected by the stored "
                         "transition states") from None
    return [(nodes[0], None)] + [(b, tree[a][b]["ts"]) for a, b in zip(nodes, nodes[1:])]


def barriers_to_global_minimum(entry: CompositionEntry) -> dict[int, float]:
    """For each cluster connected to cluster 1: the highest TS energy on its lowest-barrier path
    to cluster 1 minus its own energy (0 for cluster 1 itself)."""
    g = rearrangement_network(entry)
    tree = nx.minimum_spanning_tree(lowest_ts_graph(g), weight="energy")
    out = {}
    for c in entry.clusters:
        if c.index == 1:
            out[1] = 0.0
        elif nx.has_path(tree, c.index, 1):
            path = nx.shortest_path(tree, c.index, 1)
            out[c.index] = max(tree[a][b]["energy"] for a, b in zip(path, path[1:])) - c.energy
    return out


def connected_components(entry: CompositionEntry, transition_states: list | None = None) -> list[set]:
    """Sets of cluster indices joined by transition states, the global minimum's first."""
    g = rearrangement_network(entry, transition_states)
    return sorted((set(c) for c in nx.connected_components(g)), key=min)


def barrier_probability_correlation(barriers: dict, sample) -> tuple[float, float, int]:
    """Spearman (rho, p-value, n) of a sample's probabilities against the barriers to cluster 1
    (barriers_to_global_minimum), over the clusters 2, 3, ... joined to cluster 1."""
    from scipy.stats import spearmanr
    pairs = [(b, float(sample.probability[i - 1])) for i, b in sorted(barriers.items()) if i != 1 and b is not None]
    if len(pairs) <= 2:
        return float("nan"), float("nan"), len(pairs)
    rho, pval = spearmanr([b for b, _ in pairs], [p for _, p in pairs])
    return float(rho), float(pval), len(pairs)
