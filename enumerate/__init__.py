"""enumerate: exhaustive growth of MS clusters of size N from those of size N - 1.

Import its modules explicitly (``from enumerate import grow``): a bare
``import enumerate`` would shadow the builtin inside the importing module.
"""
