"""The pair potential and what follows from it for a configuration.

pair: the Lennard-Jones-like pair law U(r) = eps_ij [(sigma_ij/r)^m - 2 (sigma_ij/r)^n]
with its mixing rules and cutoff (`Potential`); energy: the energy and gradient kernels;
hessian: the analytic Hessian.  Units: eps_LL, sigma_LL.  May import: landscape.errors.
"""
