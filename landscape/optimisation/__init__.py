"""From a configuration to a classified minimum.

minimize: L-BFGS and the Newton finish for one configuration; batch_minimize: the same for a
block of configurations in one numba kernel; stability: the mechanical-stability test
(Hessian spectrum, contact classes); classify: quench a configuration and say which
catalogued minimum it reached, or that it is new, unstable or fragmented.  May import the
layers below (errors, parallel, potentials, settings, model, identity).
"""
