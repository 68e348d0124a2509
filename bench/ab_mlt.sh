#!/usr/bin/env bash
# bench/ab_mlt.sh ROUNDS A/bench_mlt B/bench_mlt: two builds of bench_mlt, interleaved, on the
# bundled Cornell box's gold edit (128x128, 32 mutations per pixel: pt, pssmlt, difference, pair)
# and the shared veach-mis (160x90, 64: pt, pssmlt). Prints every run= line prefixed with case=
# and v=A|B; compare medians (this machine spreads single runs by +-20 %). Run from the repository
# root with ../shared beside it, nothing else running. The order of A and B reverses every second
# round (ABBA), since this VM's speed drifts within minutes; bench/ab_mlt_summary.py prints the
# medians and rounds won from the output.
set -euo pipefail
rounds=$1
a=$2
b=$3
for i in $(seq "$rounds"); do
    variants="A B"
    [ $((i % 2)) = 0 ] && variants="B A"
    for v in $variants; do
        bin=$a
        [ "$v" = B ] && bin=$b
        "$bin" scenes/cornell-box/scene.pbrt --edit scenes/cornell-box/edits/tallbox-gold.pbrt \
            --resolution 128x128 --spp 32 2>&1 | grep "^run=" | sed "s/^/case=gold round=$i v=$v /"
        "$bin" ../shared/scenes/veach-mis/scene-v4.pbrt --resolution 160x90 --spp 64 2>&1 |
            grep "^run=" | sed "s/^/case=veach round=$i v=$v /"
    done
done
