"""Catalogues and coordinate files on disk.

hdf5: the catalogue's HDF5 format (read_catalog checks what readers rely on; write_catalog
writes atomically); updates: locked read-merge-write updates shared by every writer;
addresses: CATALOG:COMPOSITION:INDEX and composition lists; coordinates: CSV and extended
XYZ files of one cluster; atomic: writing a file or folder so that nobody sees it
half-written.  May import the layers below (errors ... optimisation).
"""
