"""How often each cluster forms: random processes that end in a classified minimum.

quench: uniform random starts quenched to a minimum; basin: basin-hopping chains;
dynamics: the Langevin (BAOAB) integrator kernels; protocols: the paper's cooling
(protocol 1) and insertion (protocol 2) runs and the equilibrium sampler.  Every process
takes a seed and is split into blocks with their own streams (settings.child_rng), so
results do not depend on the workers.  May import the layers below (errors ... storage).
"""
