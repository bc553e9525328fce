"""landscape: the physics of small bidisperse 2D bubble clusters.

Potential, energy, gradient, Hessian, minimiser, mechanical-stability test,
contacts, canonical labels and catalogue I/O.  Units: eps_LL, sigma_LL, mass 1, k_B = 1.
"""
__version__ = "0.1.0"
