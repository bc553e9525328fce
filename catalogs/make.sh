#!/usr/bin/env bash
# Rebuild every shipped catalogue exactly as shipped: growth, the basin-hopping
# completeness check, the sizes past seven, the 3S3L samples of (12,6) and (30,50) JKR, and
# the transition states, then the graph-side certificate.
# Run from the repository root:  bash catalogs/make.sh   (about 2 hours on 2 cores)
set -euo pipefail
for spec in "12,6 jkr" "15,8 jkr" "20,10 jkr" "30,50 jkr" "12,6 cubic" "12,6 uniform"; do
    set -- $spec
    clusters build --potential "$1" --mixing "$2" --quiet --fresh
done
for f in catalogs/lj*.h5; do
    echo "=== $f"
    clusters complete "$f" --steps 5000 --chains 4 --quenches 0 --perturbations 0 --mode-amplitudes 0 --newton-from 1e-6 --seed 1
done
# N = 8 for every potential and N = 9 for (12,6) JKR: grown from the checked size below, each new
# size checked (basin hopping and random quenches, 50 trials of each per catalogued minimum)
# before the next grows from it; the shipped files were made before the neighbourhood survey
# existed, hence --perturbations 0, and before the check's trials handed over to Newton at
# 1e-2, hence --newton-from 1e-6 on every line that checks; the survey's copies descended with the chains'
# pull until 2026-12-17 (the session after the evening's), hence --perturbation-pull 0.02 on the
# survey lines before the unpulled checks below
for spec in "12,6 jkr" "15,8 jkr" "20,10 jkr" "30,50 jkr" "12,6 cubic" "12,6 uniform"; do
    set -- $spec
    clusters build --potential "$1" --mixing "$2" --nmax 8 --effort 50 --perturbations 0 --mode-amplitudes 0 --newton-from 1e-6 \
        --seed 1 --quiet
done
clusters build --potential 12,6 --mixing jkr --nmax 9 --effort 50 --perturbations 0 --mode-amplitudes 0 --newton-from 1e-6 --seed 1 --quiet
# the neighbourhood survey's additions to cubic N = 8 and (12,6) JKR N = 9 (2026-12-17)
clusters complete catalogs/lj12-6_cubic.h5 --n 8 --seed 1 --effort 25 --perturbations 60 --mode-amplitudes 0 --perturbation-pull 0.02 --newton-from 1e-6 --quiet
clusters complete catalogs/lj12-6_jkr.h5 --n 9 --seed 2 --effort 25 --perturbations 60 --mode-amplitudes 0 --perturbation-pull 0.02 --newton-from 1e-6 --quiet
# a 4S5L variant of N = 9 that the default check of a fresh `clusters build --nmax 9` (seed 0,
# 2026-12-17 evening) found and no check of the shipped file reached: added from its coordinates
# (the unpulled survey of later checks reaches it: the seed-4 and seed-6 default checks of 4S5L
# re-find it in a copy of the shipped file without it, 2026-12-17)
clusters identify catalogs/lj12-6_jkr.h5 catalogs/additions/lj12-6_jkr_4S5L_-13.704412.csv --add
# the default check of 2026-12-17 evening on (15,8) JKR N = 8: one 4S4L cluster only the random quenches reached
clusters complete catalogs/lj15-8_jkr.h5 --n 8 --seed 3 --effort 25 --perturbations 60 --mode-amplitudes 0 --perturbation-pull 0.02 --newton-from 1e-2 --quiet
# the evidence for (12,6) JKR N = 9: a check at four times the default effort (2026-12-17; added nothing)
clusters complete catalogs/lj12-6_jkr.h5 --n 9 --seed 3 --effort 100 --perturbations 60 --mode-amplitudes 0 --perturbation-pull 0.02 --newton-from 1e-2 --quiet
# the same default check as (15,8)'s on the other N = 8 files (2026-12-17; it added nothing), so that
# every shipped N = 8 holds a check with all three searches
for name in lj12-6_jkr lj12-6_uniform lj20-10_jkr lj30-50_jkr; do
    clusters complete "catalogs/$name.h5" --n 8 --seed 3 --effort 25 --perturbations 60 --mode-amplitudes 0 --perturbation-pull 0.02 --newton-from 1e-2 --quiet
done
# the check's default until the normal-mode displacements (effort 25, 60 copies, no modes)
OLD="--effort 25 --perturbations 60 --mode-amplitudes 0"
# the default check after the survey lost its pull (2026-12-17, later): seeds 4 and 5 on every N = 8
# and on (12,6) JKR N = 9, seed 6 on cubic and uniform N = 8; ten variants added, all by the survey
for seed in 4 5; do
    for name in lj12-6_jkr lj12-6_cubic lj12-6_uniform lj15-8_jkr lj20-10_jkr lj30-50_jkr; do
        clusters complete "catalogs/$name.h5" --n 8 --seed $seed $OLD --quiet
    done
    clusters complete catalogs/lj12-6_jkr.h5 --n 9 --seed $seed $OLD --quiet
done
for name in lj12-6_uniform lj12-6_cubic; do clusters complete "catalogs/$name.h5" --n 8 --seed 6 $OLD --quiet; done
# the first check to store the survey's own saturation curve, drawn in the README (2026-12-17, later)
clusters complete catalogs/lj12-6_jkr.h5 --n 8 --seed 7 $OLD --quiet
# the default check with the survey's normal-mode displacements (effort 6, 30 copies, modes 0.9;
# 2026-12-17, the session after): seed 8 on every N = 8 and on (12,6) JKR N = 9; nothing added
for name in lj12-6_jkr lj12-6_cubic lj12-6_uniform lj15-8_jkr lj20-10_jkr lj30-50_jkr; do
    clusters complete "catalogs/$name.h5" --n 8 --seed 8 --quiet
done
clusters complete catalogs/lj12-6_jkr.h5 --n 9 --seed 8 --quiet
for name in lj12-6_jkr lj30-50_jkr; do
    f=catalogs/$name.h5
    echo "=== samples of $f"
    clusters sample "$f" --protocol quench --composition 3S3L --runs 10000 --seed 1 --name quench
    clusters sample "$f" --protocol basin-hopping --composition 3S3L --runs 20000 --seed 1 --name basin-hopping
    clusters sample "$f" --protocol cooling --composition 3S3L --runs 10000 --rate 0.1 --t0 0.5 --boundary open \
        --seed 1 --name protocol1-open-R0.1
    clusters sample "$f" --protocol insertion --composition 3S3L --order all --runs 1000 --rate 0.1 --t0 0.5 \
        --seed 1 --name protocol2-R0.1
    clusters sample "$f" --protocol cooling --composition 3S3L --runs 10000 --rate 0.1 --t0 0.2 --boundary open \
        --seed 1 --name protocol1-open-R0.1-T0.2
done
# transition states: every composition N <= 7 of (12,6) and (30,50) JKR, N <= 6 of the others
for name in lj12-6_jkr lj30-50_jkr; do
    for n in 3 4 5 6 7; do clusters connect "catalogs/$name.h5" --n $n --seed 1 --quiet; done
done
for name in lj12-6_cubic lj12-6_uniform lj15-8_jkr lj20-10_jkr; do
    for n in 3 4 5 6; do clusters connect "catalogs/$name.h5" --n $n --seed 1 --quiet; done
done
# every file re-checked from its own positions, descents from every transition state included
for name in lj12-6_jkr lj15-8_jkr lj20-10_jkr lj30-50_jkr lj12-6_cubic lj12-6_uniform; do
    clusters verify "catalogs/$name.h5" --deep --quiet
done
# the graph-side certificate (docs/certify.md): every composition N <= 7 of every file, and N = 8
# of (12,6) and (30,50) JKR (about 25 minutes each)
for name in lj12-6_jkr lj30-50_jkr lj15-8_jkr lj20-10_jkr lj12-6_cubic lj12-6_uniform; do
    clusters certify "catalogs/$name.h5" --quiet
done
for name in lj12-6_jkr lj30-50_jkr; do
    clusters certify "catalogs/$name.h5" --n 8 --quiet
done
