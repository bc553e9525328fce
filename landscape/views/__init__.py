"""Pictures, pages and exports: everything a person looks at.

plots: matplotlib figures (galleries, counts, probabilities, disconnectivity graphs, thermo,
explain); svg: cluster drawings for the site; site: the static HTML catalogue; export:
extxyz, JSON and CSV.  Every output is written atomically (storage.atomic).  May import
every layer below; nothing below imports a view.
"""
