#!/bin/bash
# bench/ab_kernels.sh: two copies of kernels/ under one build, path-tracing throughput interleaved
# in one sitting, medians and rounds won.
#
#   A=/tmp/a/kernels B=kernels bench/ab_kernels.sh [ROUNDS]
#
# One binary serves both: the kernels are read from the folder in MLTEDIT_KERNEL_DIR instead of
# the embedded copy (host/cl/kernel_sources.cpp), so only the kernel change differs. Each round
# runs bench_pathtrace --repeat 3 (16 spp, maxdepth 5, roulette off) on the Cornell box,
# veach-mis and coffee with A, then B, in the reverse order every second round (ABBA: this VM's
# speed drifts within minutes). Prints per case the median paths/s of each, B / A and the rounds
# B won (bench/ab_summary.py). BUILD (default build) holds bench_pathtrace; SCENES_DIR the shared
# scenes.
#
#   A_BENCH=old/build/bench_pathtrace B_BENCH=build/bench_pathtrace bench/ab_kernels.sh [ROUNDS]
#
# compares two builds instead (their embedded kernels), in the same rounds; A_BENCH or B_BENCH
# replaces that side's kernel folder. bench/ab_paired.sh runs the same cases paired in time.
set -euo pipefail
N=${1:-4}
HERE=$(cd "$(dirname "$0")" && pwd)
SH=${SCENES_DIR:-$HERE/../../shared/scenes}
BENCH=${BUILD:-$HERE/../build}/bench_pathtrace
A_BENCH=${A_BENCH:-}
B_BENCH=${B_BENCH:-}
[ -n "$A_BENCH" ] || A=${A:?set A to a kernels folder (or A_BENCH to a bench_pathtrace)}
[ -n "$B_BENCH" ] || B=${B:?set B to a kernels folder (or B_BENCH to a bench_pathtrace)}
declare -A CASES=(
 [cornell]="$SH/cornell-box/scene-v4.pbrt --resolution 256x256"
 [veach]="$SH/veach-mis/scene-v4.pbrt --resolution 320x180"
 [coffee]="$SH/coffee/scene-v4.pbrt --lenient --resolution 200x250")
ORDER="cornell veach coffee"
RUNS=$(mktemp)
trap 'rm -f "$RUNS"' EXIT
for i in $(seq "$N"); do
  variants="A B"; [ $((i % 2)) = 0 ] && variants="B A"
  for v in $variants; do
    bin=$BENCH dir=
    if [ $v = A ]; then if [ -n "$A_BENCH" ]; then bin=$A_BENCH; else dir=$A; fi
    elif [ -n "$B_BENCH" ]; then bin=$B_BENCH; else dir=$B; fi
    for c in $ORDER; do
      r=$(env ${dir:+MLTEDIT_KERNEL_DIR=$dir} "$bin" ${CASES[$c]} --spp 16 --maxdepth 5 \
            --repeat 3 --rr off | grep -o 'paths_per_s=[^ ]*' | cut -d= -f2)
      echo "$i $c $v $r" | tee -a "$RUNS"
    done
  done
done
python3 "$HERE/ab_summary.py" "$RUNS" $ORDER
