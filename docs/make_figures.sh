#!/usr/bin/env bash
# The figures of README.md and the docs/ guide, from the shipped catalogues.  Run from the repository root.
set -euo pipefail
out=docs
clusters plot catalogs/lj12-6_jkr.h5 --kind gallery --composition 3S3L --out $out/gallery_3S3L_lj12-6_jkr.png
clusters plot catalogs/lj30-50_jkr.h5 --kind gallery --composition 3S3L --out $out/gallery_3S3L_lj30-50_jkr.png
clusters gap --composition 3S3L --potentials 12,6 15,8 20,10 30,50 --out $out/gap_3S3L_jkr.png
for name in lj12-6_jkr lj30-50_jkr; do
    clusters plot catalogs/$name.h5 --kind energy-probability --composition 3S3L --sample quench \
        --out $out/energy-probability_3S3L_${name}_quench.png
    clusters plot catalogs/$name.h5 --kind energy-probability --composition 3S3L --sample protocol1-open-R0.1-T0.2 \
        --out $out/energy-probability_3S3L_${name}_protocol1.png
done
clusters plot catalogs/lj12-6_jkr.h5 --kind probabilities --composition 3S3L \
    --samples protocol1-open-R0.1-T0.2,catalogs/lj30-50_jkr.h5:protocol1-open-R0.1-T0.2 --out $out/protocol1_3S3L.png
clusters plot catalogs/lj12-6_jkr.h5 --kind probabilities --composition 3S3L \
    --samples protocol2-R0.1-LLLSSS,protocol2-R0.1-SSSLLL,protocol2-R0.1-LSLSLS,protocol1-open-R0.1 \
    --out $out/protocol2_3S3L_lj12-6_jkr.png
clusters plot catalogs/lj12-6_jkr.h5 --kind counts --with catalogs/lj30-50_jkr.h5,catalogs/lj15-8_jkr.h5,catalogs/lj12-6_uniform.h5 --out $out/counts_lj12-6_jkr.png
clusters plot catalogs/lj12-6_jkr.h5 --kind saturation --n 8 --out $out/saturation_N8_lj12-6_jkr.png
for name in lj12-6_jkr lj30-50_jkr; do
    clusters plot catalogs/$name.h5 --kind disconnectivity --composition 3S3L --sample protocol1-open-R0.1-T0.2 \
        --out $out/disconnectivity_3S3L_${name}.png
done
clusters paths catalogs/lj12-6_jkr.h5 --composition 3S3L --from 24 --to 1 --plot $out/path_3S3L_lj12-6_jkr.png
for name in lj12-6_jkr lj30-50_jkr; do
    clusters plot catalogs/$name.h5 --kind explain --composition 3S3L --sample protocol1-open-R0.1-T0.2 \
        --out $out/explain_3S3L_${name}.png
done
clusters plot catalogs/lj12-6_jkr.h5 --kind explain --composition 3S3L --sample protocol2-R0.1-LLLSSS \
    --out $out/explain_protocol2_3S3L_lj12-6_jkr.png
clusters plot catalogs/lj12-6_jkr.h5 --kind thermo --composition 3S3L --out $out/thermo_3S3L_lj12-6_jkr.png
# the HTML catalogue and its screenshot (needs Debian's chromium)
clusters html catalogs/lj12-6_jkr.h5 --out build/site
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1200,900 \
    --screenshot=$out/site_3S3L_lj12-6_jkr.png "file://$PWD/build/site/3S3L.html" 2>/dev/null
