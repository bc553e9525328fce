"""Transition states and the rearrangement network.

saddle: eigenvector-following and band kernels; floppy: walks along the soft modes of a
hypostatic minimum; search: single-ended searches from every minimum, their ends, and the
connection of one composition (deduplication, the band stage, minima found, renumbering);
network: the graph of minima and transition states; disconnectivity: the disconnectivity
graph's tree and layout.  May import the layers below (errors ... sampling) and enumerate.
"""
