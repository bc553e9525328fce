"""When are two configurations the same cluster, and which catalogued one is it.

contacts: the contact graph (pairs inside the well); labels: canonical labels of coloured
contact graphs (pynauty); graph_keys and known_minima: the keys that find a catalogued
minimum fast; minima_index: the one same-minimum rule; distance: rigid alignment and Delta R;
compare: matching the clusters of two catalogues.  May import: the layers below
(errors, parallel, potentials, settings, model).
"""
