"""Questions asked across catalogues or of a measured cluster.

identify: name a measured cluster (a coordinate file) by the catalogue's index; gap: the
peripheral gap of a cluster against the range of the potential; sweep: one catalogue per
potential, mixing rule and size ratio, and the table of them; verify, upgrade: a catalogue
re-checked and brought to the current format.  May import the layers
below (errors ... thermodynamics) and enumerate.
"""
