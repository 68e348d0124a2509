#!/bin/bash
# bench/ab_wavefront.sh: issue 12's wavefront probe (bench_wavefront) against the product's path
# tracer (bench_pathtrace), timed at the same moment, one thread and one core each.
#
#   bench/ab_wavefront.sh [ROUNDS] [BUILD]
#
# As bench/ab_paired.sh: A and B start together, each with one PoCL thread
# (POCL_MAX_PTHREAD_COUNT=1) pinned to its own core, and swap cores every round, so this VM's
# drift hits both alike; read the medians of the per-round B / A (bench/ab_summary.py). A is
# always the product (bench_pathtrace --rr off); B is the probe: eight paths per work-item with
# float8 shading (case paths8), the wavefront with a float8 shade stage (simd8) or a scalar one
# (scalar); SHADES picks the cases. The shared Cornell box (SCENE), 256x256 (RESOLUTION),
# 16 spp, maxdepth 5; EDIT applies an edit to it in both (the probe handles untextured diffuse
# materials and isotropic rough conductors); PROBE_ARGS adds options to the probe's runs (e.g.
# "--paths-per-pixel 8 --pixel-major": eight lanes are eight samples of one pixel). Then both image means at 64 spp, two threads: the probe's from its own
# output, the product's from `mltedit render --rr off` (they agree within noise, not in bits).
# Needs 2 cores and nothing else running.
set -euo pipefail
N=${1:-6}
BUILD=${2:-build}
HERE=$(cd "$(dirname "$0")" && pwd)
SCENE=${SCENE:-$HERE/../../shared/scenes/cornell-box/scene-v4.pbrt}
ARGS="--resolution ${RESOLUTION:-256x256} --maxdepth 5${EDIT:+ --edit $EDIT}"
RUNS=$(mktemp -d)
trap 'rm -rf "$RUNS"' EXIT
for i in $(seq "$N"); do
  ca=0 cb=1
  [ $((i % 2)) = 0 ] && ca=1 cb=0
  for c in ${SHADES:-paths8 simd8 scalar}; do
    POCL_MAX_PTHREAD_COUNT=1 taskset -c $ca "$BUILD/bench_pathtrace" "$SCENE" $ARGS --spp 16 \
      --repeat 3 --rr off > "$RUNS/A" 2>&1 &
    POCL_MAX_PTHREAD_COUNT=1 taskset -c $cb "$BUILD/bench_wavefront" "$SCENE" $ARGS --spp 16 \
      --repeat 3 --shade $c ${PROBE_ARGS:-} > "$RUNS/B" 2>&1 &
    wait
    for v in A B; do
      echo "$i $c $v $(grep -o 'paths_per_s=[^ ]*' "$RUNS/$v" | cut -d= -f2)" | tee -a "$RUNS/log"
    done
    grep -o 'generate_s.*shadow_s=[^ ]*' "$RUNS/B"
  done
done
python3 "$HERE/ab_summary.py" "$RUNS/log" ${SHADES:-paths8 simd8 scalar}
echo "probe's mean, 64 spp: $("$BUILD/bench_wavefront" "$SCENE" $ARGS --spp 64 --repeat 1 |
  grep -o 'mean=[^ ]*')"
"$BUILD/mltedit" render "$SCENE" $ARGS --spp 64 --rr off -q -o "$RUNS/product.exr"
echo "product's mean, 64 spp: $("$BUILD/mltedit" diff "$RUNS/product.exr" "$RUNS/product.exr" |
  head -1 | sed 's/.*mean //')"
