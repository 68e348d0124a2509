#!/bin/bash
# bench/ab_paired.sh: two path tracers timed at the same moment, one thread and one core each.
#
#   A=old/build/bench_pathtrace B=build/bench_pathtrace bench/ab_paired.sh [ROUNDS]
#
# Why: this VM's speed drifts by 10 - 20 % within minutes, so runs one after the other (even in
# ABBA order, bench/ab_kernels.sh) compare the drift as much as the builds. Here A and B start
# together, each with one PoCL thread (POCL_MAX_PTHREAD_COUNT=1) pinned to its own core (taskset),
# and swap cores every round, so a drift hits both alike. Per case (bench/ab_summary.py) it
# prints the median over rounds of each pair's B / A (the figure to read), its range, and the
# rounds B won; single pairs stray when one core is disturbed, so read only the medians. An
# A / A run (the same binary twice) shows the method's own spread. A may be a wrapper script
# that sets MLTEDIT_KERNEL_DIR, to compare two kernel folders under one build. Needs 2 cores
# and nothing else running.
#
# Cases (CASES, default "cornell veach coffee"): the Cornell box 256x256, veach-mis 320x180 and
# coffee 200x250 (--lenient) at 8 spp, and "terrain" at 256x256 and 4 spp from the scene in
# TERRAIN (bench/gen_mesh.py writes it); "cornell-EDIT" is the bundled Cornell box with
# scenes/cornell-box/edits/EDIT.pbrt (cornell-shortbox-glass), 256x256, 8 spp. bench_pathtrace
# --maxdepth 5 --repeat 3 --rr off.
set -euo pipefail
N=${1:-8}
HERE=$(cd "$(dirname "$0")" && pwd)
SH=${SCENES_DIR:-$HERE/../../shared/scenes}
A=${A:?set A to a bench_pathtrace}
B=${B:?set B to a bench_pathtrace}
CASES=${CASES:-cornell veach coffee}
RUNS=$(mktemp -d)
trap 'rm -rf "$RUNS"' EXIT
export POCL_MAX_PTHREAD_COUNT=1
for i in $(seq "$N"); do
  ca=0 cb=1
  [ $((i % 2)) = 0 ] && ca=1 cb=0
  for c in $CASES; do
    case $c in
      cornell) args="$SH/cornell-box/scene-v4.pbrt --resolution 256x256 --spp 8" ;;
      veach) args="$SH/veach-mis/scene-v4.pbrt --resolution 320x180 --spp 8" ;;
      coffee) args="$SH/coffee/scene-v4.pbrt --lenient --resolution 200x250 --spp 8" ;;
      terrain) args="${TERRAIN:?set TERRAIN to the scene of bench/gen_mesh.py} --resolution 256x256 --spp 4" ;;
      cornell-*) args="$HERE/../scenes/cornell-box/scene.pbrt --edit $HERE/../scenes/cornell-box/edits/${c#cornell-}.pbrt --resolution 256x256 --spp 8" ;;
      *) echo "ab_paired.sh: unknown case $c" >&2; exit 2 ;;
    esac
    taskset -c $ca "$A" $args --maxdepth 5 --repeat 3 --rr off > "$RUNS/A" 2>&1 &
    taskset -c $cb "$B" $args --maxdepth 5 --repeat 3 --rr off > "$RUNS/B" 2>&1 &
    wait
    for v in A B; do
      echo "$i $c $v $(grep -o 'paths_per_s=[^ ]*' "$RUNS/$v" | cut -d= -f2)" | tee -a "$RUNS/log"
    done
  done
done
python3 "$HERE/ab_summary.py" "$RUNS/log" $CASES
