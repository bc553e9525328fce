"""Predictions of how often each cluster forms, held against a measured sample.

Three predictions for a sample of a cooling protocol (T0, rate R in its parameters), and a
fourth, assembly (landscape.sampling.assembly), for a protocol-2 (insertion) sample:
  equilibrium  the harmonic-superposition occupation at T0 (landscape.thermodynamics.harmonic);
  basin        the basin-volume null model: the probabilities of a random-quench sample
               (each cluster's share of the starts that drain into it);
  kinetic      the master equation on the transition-state network, cooled from T0 to 0 at R,
               started from the equilibrium at T0 (no escape to fragments: the measured
               probabilities are those of the runs that stayed whole);
  basin_anneal protocol 1 as it runs: the gas collapses into the basins a random start drains
               into (the basin probabilities, assembly), then the clusters rearrange over the
               network's barriers as they cool from T0 at R (the same master equation started
               from the basins, rearrangement).  basin_anneal - basin is what rearrangement
               moves.
Agreement with the measured probabilities: total-variation distance (1/2 sum |p - q|),
Spearman's rank correlation, and a chi-square goodness-of-fit p-value over the clusters with
at least 5 expected runs.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from landscape.model.records import CompositionEntry, Sample
from landscape.errors import InputError


@dataclass
class Agreement:
    total_variation: float
    spearman_rho: float
    spearman_p: float
    chi2_p: float
    bins: int           # clusters in the chi-square test


def agreement(sample: Sample, predicted: np.ndarray) -> Agreement:
    from scipy.stats import chisquare, spearmanr
    measured = sample.probability
    tv = 0.5 * float(np.sum(np.abs(measured - predicted)))
    rho, p_rho = spearmanr(measured, predicted)
    expected = predicted * sample.classified
    keep = expected >= 5
    chi_p = np.nan
    if keep.sum() >= 2:
        obs = sample.counts[keep].astype(float)
        exp = expected[keep] * obs.sum() / expected[keep].sum()
        chi_p = float(chisquare(obs, exp).pvalue)
    return Agreement(tv, float(rho), float(p_rho), chi_p, int(keep.sum()))


def cooling_parameters(sample: Sample, t0: float | None, rate: float | None) -> tuple[float, float]:
    """(T0, R) from the sample's parameters unless given."""
    t0 = t0 if t0 is not None else sample.parameters.get("t0")
    rate = rate if rate is not None else sample.parameters.get("rate")
    if t0 is None or rate is None:
        raise InputError(f"sample {sample.name!r} ({sample.protocol}) records no T0 and cooling rate: "
                         "give --t0 and --rate")
    return float(t0), float(rate)


def predictions(entry: CompositionEntry, potential, t0: float, rate: float,
                basin_sample: Sample | None) -> dict[str, np.ndarray]:
    from landscape.thermodynamics.harmonic import anneal, occupation
    entry.require_transition_states()
    out = {"equilibrium": occupation(entry, [t0])[0]}
    if basin_sample is not None:
        out["basin"] = basin_sample.probability.copy()
    out["kinetic"] = anneal(entry, potential, t0, rate)
    if basin_sample is not None:
        out["basin_anneal"] = anneal(entry, potential, t0, rate, start="basin", basin=basin_sample.probability)
    return out


def evaporated_share(entry: CompositionEntry, potential, t0: float, rate: float, basin_sample: Sample) -> float:
    """The share of runs that basin_anneal's clusters lose to evaporation while they cool
    (landscape.thermodynamics.harmonic.evaporation: HTST over the least bound bubble's binding
    energy, tight transition state), to hold against a sample's fragmented share."""
    from landscape.thermodynamics.harmonic import anneal_open
    return 1.0 - anneal_open(entry, potential, t0, rate, start="basin", basin=basin_sample.probability,
                             evaporate=True).whole


def sample_predictions(catalog, entry: CompositionEntry, sample: Sample, t0: float | None = None,
                       rate: float | None = None, basin_sample: Sample | None = None, assembly_runs: int | None = None,
                       seed: int = 0, workers: int = 1):
    """(predictions {name: (K,)}, the assembly chain or None) for a stored sample: the three of
    `predictions` at the sample's T0 and R (or those given), and for a protocol-2 sample the
    assembly chain with its own settings."""
    from landscape.sampling.assembly import RUNS, predict_sample
    t0, rate = cooling_parameters(sample, t0, rate)
    out = predictions(entry, catalog.potential, t0, rate, basin_sample)
    chain = None
    if sample.protocol == "insertion":
        chain = predict_sample(catalog, entry, sample, t0, rate, seed=seed, workers=workers,
                               runs=RUNS if assembly_runs is None else assembly_runs)
        out["assembly"] = chain.probability
    return out, chain
