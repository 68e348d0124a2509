#!/bin/bash
# bench/ab_render.sh: two builds' path-tracing throughput, interleaved in one sitting, medians.
#
#   OLD=../base/build/mltedit NEW=build/mltedit bench/ab_render.sh [ROUNDS]
#
# Each round renders every case with OLD (as it is), NEW --rr off and NEW --rr on, one after the
# other, in the reverse order every second round (ABBA: this VM's speed drifts within minutes, and
# a fixed order put the drift into the ratios, +15 to +25 % for a change measured +6 to +11 % so),
# and keeps `mltedit render`'s own "M paths/s" (render time only). Prints the medians over
# ROUNDS (default 3) and the ratios to OLD. The terrain case is written by bench/gen_mesh.py into a
# temporary folder. This is how bench/results/throughput-issue12.md was measured (OLD = main
# before issue 12, which has no --rr).
set -euo pipefail
N=${1:-3}
HERE=$(cd "$(dirname "$0")" && pwd)
SH=${SCENES_DIR:-$HERE/../../shared/scenes}
OLD=${OLD:?set OLD to the mltedit binary to compare against}
NEW=${NEW:-$HERE/../build/mltedit}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
python3 "$HERE/gen_mesh.py" "$TMP/terrain" > /dev/null
declare -A CASES=(
 [cornell]="$SH/cornell-box/scene-v4.pbrt --resolution 256x256 --spp 16 --maxdepth 5"
 [veach]="$SH/veach-mis/scene-v4.pbrt --resolution 320x180 --spp 16 --maxdepth 5"
 [coffee5]="$SH/coffee/scene-v4.pbrt --lenient --resolution 200x250 --spp 16 --maxdepth 5"
 [coffee17]="$SH/coffee/scene-v4.pbrt --lenient --resolution 200x250 --spp 16 --maxdepth 17"
 [terrain]="$TMP/terrain/scene.pbrt --resolution 256x256 --spp 16 --maxdepth 5")
ORDER="cornell veach coffee5 coffee17 terrain"
for i in $(seq "$N"); do
  for c in $ORDER; do
    variants="old off on"; [ $((i % 2)) = 0 ] && variants="on off old"
    for v in $variants; do
      if [ $v = old ]; then cmd="$OLD render ${CASES[$c]}"; else cmd="$NEW render ${CASES[$c]} --rr $v"; fi
      r=$($cmd -o "$TMP/out.exr" 2>&1 | grep -o "[0-9.]* M paths/s" | cut -d' ' -f1)
      echo "$c $v $r" >> "$TMP/runs.txt"
    done
  done
done
python3 - "$TMP/runs.txt" $ORDER <<'PY'
import collections, statistics, sys
d = collections.defaultdict(list)
for line in open(sys.argv[1]):
    c, v, r = line.split()
    d[(c, v)].append(float(r))
for c in sys.argv[2:]:
    o, f, n = (statistics.median(d[(c, v)]) for v in ("old", "off", "on"))
    print(f"{c:9s} old {o:.3f}  new rr off {f:.3f} ({f / o:.2f}x)  new rr on {n:.3f} "
          f"({n / o:.2f}x)  M paths/s, medians of {len(d[(c, 'old')])}")
PY
