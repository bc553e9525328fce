"""The data model: what a catalogue holds, in memory.

records: `Cluster`, `Sample`, `CompositionEntry`, `Catalog`; composition: species arrays and
composition names (`3S3L`).  May import: landscape.errors, landscape.potentials,
landscape.settings.  No file format and no view lives here (landscape.storage and
landscape.views build on this).
"""
