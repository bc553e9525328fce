"""Equilibrium and kinetics from the stored minima and transition states.

harmonic: the harmonic superposition (occupation probabilities, heat capacity), HTST rates,
the master equation for a cooling run, and temperature lists; explain: which of equilibrium,
basin volume and kinetics accounts for a sampled probability.  Units: k_B T in eps_LL.
May import the layers below (errors ... transitions).
"""
