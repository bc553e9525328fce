"""clusters distance: Delta R between two clusters (catalogue addresses or coordinate files)."""
from __future__ import annotations


def add_arguments(p):
    p.add_argument("a", help="CATALOG:COMPOSITION:INDEX, or a CSV (species,x,y) / extxyz file")
    p.add_argument("b", help="the same for the second cluster")
    p.add_argument("--scale", type=float, default=1.0,
                   help="multiply file coordinates by this to reach sigma_LL (default 1)")


def run(args) -> int:
    import sys

    from landscape.storage.addresses import resolve_cluster
    from landscape.storage.hdf5 import read_catalog
    from landscape.identity.distance import align
    from landscape.storage.coordinates import check_scale
    from landscape.analysis.identify import units_hint

    check_scale(args.scale)
    pa, sa, la = resolve_cluster(args.a, args.scale)
    pb, sb, lb = resolve_cluster(args.b, args.scale)
    al = align(pa, sa, pb, sb)
    for text, (p, s) in ((args.a, (pa, sa)), (args.b, (pb, sb))):
        other = args.b if text == args.a else args.a
        if ".h5:" in other and ".h5:" not in text:   # a file beside a catalogue cluster: check its units
            hint = units_hint(p, s, read_catalog(other.split(":")[0]).potential)
            if hint:
                print(f"hint ({text}): {hint}", file=sys.stderr)
    print(f"Delta R = {al.distance:.6f} sigma_LL  ({la} vs {lb}; {'with' if al.reflected else 'without'} reflection)"
          + ("" if al.exact else "; approximate: too many permutations for the exact search, "
             "assignment search used (an upper bound)"))
    return 0
