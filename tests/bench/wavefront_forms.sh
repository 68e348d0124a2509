#!/usr/bin/env bash
# tests/bench/wavefront_forms.sh BENCH_WAVEFRONT SCENES_DIR: keeps issue 12's probe
# (bench_wavefront, bench/README.md) from rotting. Its three forms compute the same lanes in
# the same order, so on the bundled Cornell box they must print the same image mean to the last
# digit, and its float8 forms the same on the gold edit (mixed diffuse and conductor lanes); a
# scene it does not support (the glass edit) must be refused with a message, not rendered.
set -euo pipefail
bin=$1
scenes=$2
scene="$scenes/cornell-box/scene.pbrt"
args="--resolution 32x32 --spp 4 --repeat 1"
mean() { "$bin" "$@" | grep -o 'mean=[^ ]*'; }
a=$(mean "$scene" $args --shade paths8)
b=$(mean "$scene" $args --shade simd8)
c=$(mean "$scene" $args --shade scalar)
echo "diffuse: paths8 $a, simd8 $b, scalar $c"
[ -n "$a" ] && [ "$a" = "$b" ] && [ "$a" = "$c" ]
gold="--edit $scenes/cornell-box/edits/tallbox-gold.pbrt"
d=$(mean "$scene" $gold $args --shade paths8)
e=$(mean "$scene" $gold $args --shade simd8)
echo "gold: paths8 $d, simd8 $e"
[ -n "$d" ] && [ "$d" = "$e" ] && [ "$d" != "$a" ]
if msg=$("$bin" "$scene" --edit "$scenes/cornell-box/edits/shortbox-glass.pbrt" $args 2>&1); then
    echo "the glass edit was rendered: $msg"
    exit 1
fi
echo "glass: $msg"
grep -q 'supports' <<< "$msg"
