"""Disconnectivity graphs (Becker and Karplus 1997; Wales, *Energy Landscapes*, 2003).

At each of `levels` energies E from just above the highest transition state needed to join
the global minimum's component down to its lowest minimum, the minima below E fall into
groups that are joined by transition states below E.  The tree of those groups, drawn with
energy upwards, is the graph: a branch splits where a barrier separates its minima, and each
minimum's line ends at its energy.  Minima not joined to the global minimum are left out and
listed.
"""
from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from landscape.model.records import CompositionEntry
from landscape.transitions.network import lowest_ts_graph, rearrangement_network


@dataclass
class DisconnectivityGraph:
    segments: list            # [((x0, E0), (x1, E1)), ...] in eps_LL
    leaves: dict              # cluster index -> (x, energy)
    levels: np.ndarray        # the energies at which groups were formed, descending
    left_out: list            # clusters not joined to the global minimum


def disconnectivity(entry: CompositionEntry, levels: int = 20) -> DisconnectivityGraph:
    g = lowest_ts_graph(rearrangement_network(entry))
    main = nx.node_connected_component(g, 1) if 1 in g else set()
    left_out = sorted(set(g.nodes) - main)
    g = g.subgraph(main).copy()
    energy = {i: g.nodes[i]["energy"] for i in g.nodes}
    ts_energies = [d["energy"] for _, _, d in g.edges(data=True)]
    low = min(energy.values())
    top = max(ts_energies) if ts_energies else max(energy.values())
    step = (top - low) / max(levels - 1, 1) if top > low else 1.0
    es = top + step * 0.5 - step * np.arange(levels)

    def groups_at(E, members):
        sub = nx.Graph()
        sub.add_nodes_from(i for i in members if energy[i] < E)
        sub.add_edges_from((u, v) for u, v, d in g.edges(members, data=True)
                           if d["energy"] < E and u in sub and v in sub)
        return [set(c) for c in nx.connected_components(sub)]

    segments, leaves = [], {}
    counter = [0]

    def layout(members: set, level: int) -> float:
        """x of this group's line at energy es[level]; draws it and below."""
        E = es[level]
        if len(members) == 1 or level + 1 >= len(es):
            xs = []
            for i in sorted(members, key=lambda i: energy[i]):
                x = float(counter[0])
                counter[0] += 1
                segments.append(((x, E), (x, energy[i])))
                leaves[i] = (x, energy[i])
                xs.append(x)
            return float(np.mean(xs))
        below = sorted(groups_at(es[level + 1], members), key=lambda grp: min(energy[i] for i in grp))
        ended = [i for i in members if energy[i] >= es[level + 1]]
        xs = []
        for grp in below:
            x = layout(grp, level + 1)
            xs.append((x, es[level + 1]))
        for i in sorted(ended, key=lambda i: energy[i]):
            x = float(counter[0])
            counter[0] += 1
            leaves[i] = (x, energy[i])
            xs.append((x, energy[i]))
        centre = float(np.mean([x for x, _ in xs]))
        for x, y in xs:
            segments.append(((centre, E), (x, y)))
        return centre

    if main:
        x = layout(set(main), 0)
        segments.append(((x, es[0] + step), (x, es[0])))
    return DisconnectivityGraph(segments, leaves, es, left_out)
