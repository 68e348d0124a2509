#!/usr/bin/env bash
# bench/ab_mlt.sh ROUNDS A/bench_mlt B/bench_mlt: two builds of bench_mlt, interleaved, on the
# bundled Cornell box's gold edit (128x128, 32 mutations per pixel: pt, pssmlt, difference, pair)
# and the shared veach-mis (160x90, 64: pt, pssmlt). Prints every run= line prefixed with case=
# and v=A|B; compare medians (this machine spreads single runs by +-20 %). Run from the repository
# root with ../shared beside it, nothing else running.
set -euo pipefail
rounds=$1
a=$2
b=$3
for i in $(seq "$rounds"); do
    for v in A B; do
        bin=$a
        [ "$v" = B ] && bin=$b
        "$bin" scenes/cornell-box/scene.pbrt --edit scenes/cornell-box/edits/tallbox-gold.pbrt \
            --resolution 128x128 --spp 32 2>&1 | grep "^run=" | sed "s/^/case=gold v=$v /"
        "$bin" ../shared/scenes/veach-mis/scene-v4.pbrt --resolution 160x90 --spp 64 2>&1 |
            grep "^run=" | sed "s/^/case=veach v=$v /"
    done
done
