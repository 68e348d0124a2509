#!/usr/bin/env bash
# run_throughput.sh: the standard throughput cases of bench/README.md. Runs bench_pathtrace and
# bench_mlt and writes bench/results/throughput.md (a markdown table with the figures, the date,
# the device and the exact commands; the raw key=value lines are kept at its end).
#
#   bench/run_throughput.sh                      # uses build/ next to this folder
#   BUILD_DIR=build-release SPP=64 bench/run_throughput.sh
#
# Environment (defaults in brackets):
#   BUILD_DIR   build folder holding bench_pathtrace and bench_mlt [<repo>/build]
#   SCENES_DIR  the shared scenes (veach-mis) [<repo>/../shared/scenes]
#   SPP         samples (PT) and mutations (MLT) per pixel of every run [32]
#   SWEEP       chain counts of the sweep on the Cornell box [1024,4096,16384,65536]
#   VEACH_RES   veach-mis resolution: its 1280x720 scaled by 1/4 [320x180]
#   OUTPUT      the markdown file [<repo>/bench/results/throughput.md]
#   DEVICE      OpenCL device passed as --device, or "all": every device `mltedit devices`
#               lists, one report each (throughput-<index>.md when there are several) [all]
# Cost: about 1.45 M traced paths per unit of SPP plus ~40 s of fixed cost (bootstraps, warm-ups,
# scene loads): SPP=32 takes about 5 minutes on 2 PoCL CPU cores at ~0.2 M paths/s.
set -euo pipefail
if [[ $# -gt 0 ]]; then
    sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
    exit 2
fi

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
SCENES_DIR=${SCENES_DIR:-$ROOT/../shared/scenes}
SPP=${SPP:-32}
SWEEP=${SWEEP:-1024,4096,16384,65536}
VEACH_RES=${VEACH_RES:-320x180}
OUTPUT=${OUTPUT:-$ROOT/bench/results/throughput.md}
DEVICE=${DEVICE:-all}
MAXDEPTH=5
if [[ $DEVICE == all ]]; then
    [[ -x $BUILD_DIR/mltedit ]] || { echo "run_throughput.sh: $BUILD_DIR/mltedit is missing" >&2; exit 1; }
    mapfile -t INDICES < <("$BUILD_DIR/mltedit" devices | sed -n 's/^\[\([0-9]*\)\] .*/\1/p')
    [[ ${#INDICES[@]} -gt 0 ]] || { echo "run_throughput.sh: no OpenCL device" >&2; exit 1; }
    if [[ ${#INDICES[@]} -eq 1 ]]; then
        DEVICE=${INDICES[0]}
    else
        for i in "${INDICES[@]}"; do
            DEVICE=$i OUTPUT=${OUTPUT%.md}-$i.md "$0"
        done
        exit 0
    fi
fi

die() {
    echo "run_throughput.sh: error: $*" >&2
    exit 1
}

PT=$BUILD_DIR/bench_pathtrace
MLT=$BUILD_DIR/bench_mlt
POST=$BUILD_DIR/bench_postprocess
for bin in "$PT" "$MLT" "$POST"; do
    [[ -x $bin ]] || die "$bin is missing: build it with
    cmake -S $ROOT -B $BUILD_DIR -DCMAKE_BUILD_TYPE=Release &&
    cmake --build $BUILD_DIR --target bench_pathtrace bench_mlt bench_postprocess"
done
CORNELL=$ROOT/scenes/cornell-box/scene.pbrt
VEACH=$SCENES_DIR/veach-mis/scene-v4.pbrt
for f in "$CORNELL" "$ROOT/scenes/cornell-box/edits/tallbox-gold.pbrt" \
    "$ROOT/scenes/cornell-box/edits/shortbox-glass.pbrt" "$VEACH" \
    "$ROOT/scenes/veach-mis/edit-glossy-rough.pbrt"; do
    [[ -f $f ]] || die "scene file $f is missing"
done
DEV_ARGS=()
if [[ -n $DEVICE ]]; then DEV_ARGS=(--device "$DEVICE"); fi

LINES=()    # "case|line" for every key=value line
COMMANDS=() # every command, as run
# run CASE BINARY ARGS...: runs one benchmark, echoes it, keeps its key=value lines.
run() {
    local case=$1
    shift
    local cmd="" arg
    for arg in "$@"; do
        if [[ $arg =~ ^[A-Za-z0-9_./,:=+-]+$ ]]; then cmd+="$arg "; else cmd+="$(printf '%q' "$arg") "; fi
    done
    COMMANDS+=("${cmd% }")
    echo "+ ${cmd% }" >&2
    local out
    out=$("$@") || die "'${cmd% }' failed (exit $?)"
    [[ -n $out ]] || die "'${cmd% }' printed nothing"
    local line
    while IFS= read -r line; do
        echo "$line" >&2
        LINES+=("$case|$line")
    done <<<"$out"
}

START=$(date +%s)
echo "run_throughput.sh: SPP=$SPP (samples / mutations per pixel), maxdepth $MAXDEPTH;" \
    "expect about $((SPP * 7 + 40)) s at 0.2 M paths/s" >&2

run cornell "$PT" "$CORNELL" --resolution 256x256 --spp "$SPP" --maxdepth $MAXDEPTH --repeat 3 \
    "${DEV_ARGS[@]}"
run veach-mis "$PT" "$VEACH" --resolution "$VEACH_RES" --spp "$SPP" --maxdepth $MAXDEPTH \
    --repeat 3 "${DEV_ARGS[@]}"
run cornell/tallbox-gold "$MLT" "$CORNELL" --edit "$ROOT/scenes/cornell-box/edits/tallbox-gold.pbrt" \
    --resolution 256x256 --spp "$SPP" --maxdepth $MAXDEPTH "${DEV_ARGS[@]}"
run cornell/shortbox-glass "$MLT" "$CORNELL" \
    --edit "$ROOT/scenes/cornell-box/edits/shortbox-glass.pbrt" --resolution 256x256 --spp "$SPP" \
    --maxdepth $MAXDEPTH "${DEV_ARGS[@]}"
run veach-mis/glossy-rough "$MLT" "$VEACH" --edit "$ROOT/scenes/veach-mis/edit-glossy-rough.pbrt" \
    --resolution "$VEACH_RES" --spp "$SPP" --maxdepth $MAXDEPTH "${DEV_ARGS[@]}"
run cornell/sweep "$MLT" "$CORNELL" --resolution 256x256 --spp "$SPP" --maxdepth $MAXDEPTH \
    --chains-sweep "$SWEEP" "${DEV_ARGS[@]}"
for res in 256x256 1024x1024; do
    run postprocess "$POST" --resolution $res --repeat 3 "${DEV_ARGS[@]}"
done
ELAPSED=$(($(date +%s) - START))

# ------------------------------------------------------------------------------ the report
# kv LINE KEY: the value of KEY in a key=value line (quotes removed).
kv() {
    sed -n "s/.* $2=\(\"[^\"]*\"\|[^ ]*\).*/\1/p" <<<" $1" | tr -d '"'
}
# mega X [DIVISOR]: X / DIVISOR in millions, 3 decimals.
mega() { awk -v x="$1" -v d="${2:-1}" 'BEGIN { printf "%.3f M", x / d / 1e6 }'; }

first=${LINES[0]#*|}
DEVICE_LINE=$(kv "$first" device)
CU=$(kv "$first" compute_units)
THREADS=$(kv "$first" host_threads)
POCL=$(kv "$first" pocl_max_threads)

mkdir -p "$(dirname "$OUTPUT")"
{
    echo "# Throughput (bench/run_throughput.sh)"
    echo
    echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC'); script wall time ${ELAPSED} s"
    echo "- device: $DEVICE_LINE; compute units $CU, host threads $THREADS," \
        "POCL_MAX_PTHREAD_COUNT $POCL"
    echo "- host: $(uname -srm); $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //')"
    echo "- settings: spp $SPP (PT samples = MLT mutations per pixel), maxdepth $MAXDEPTH," \
        "Cornell box 256x256, veach-mis $VEACH_RES"
    echo "- command: \`$(printf '%s ' BUILD_DIR="$BUILD_DIR" SPP="$SPP" SWEEP="$SWEEP" \
        VEACH_RES="$VEACH_RES" ${DEVICE:+DEVICE="$DEVICE"})$0\`"
    echo
    echo "Per core = divided by the device's compute units. Ratios: PSSMLT mutations/s over PT"
    echo "paths/s at the same spp (target >= 0.9); two-scene seconds per mutation over single-scene"
    echo "(target <= 1.15). Chain figures are the chain phase; \"with bootstrap\" adds the bootstrap."
    echo
    echo "## Path tracing (bench_pathtrace, best of 3)"
    echo
    echo "| case | resolution | spp | paths/s | paths/s/core | rays/s | rays/s/core | rays/path |" \
        "peak RSS MiB | compile cold / cached s |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    for entry in "${LINES[@]}"; do
        c=${entry%%|*} l=${entry#*|}
        [[ $l == scene=* ]] || continue
        cu=$(kv "$l" compute_units)
        echo "| $c | $(kv "$l" resolution) | $(kv "$l" spp) | $(mega "$(kv "$l" paths_per_s)") |" \
            "$(mega "$(kv "$l" paths_per_s)" "$cu") | $(mega "$(kv "$l" rays_per_s)") |" \
            "$(mega "$(kv "$l" rays_per_s)" "$cu") | $(kv "$l" rays_per_path) |" \
            "$(kv "$l" peak_rss_mib) | $(kv "$l" compile_cold_s) / $(kv "$l" compile_cached_s) |"
    done
    echo "| *pbrt-v3, Cornell box (issue)* | | | | *0.22 M* | | *1.4 M* | | | |"
    echo "| *Embree, incoherent rays (issue)* | | | | | | *6 M* | | | |"
    echo
    echo "## Markov chains (bench_mlt)"
    echo
    echo "| case | run | chains | mutations | mutations/s | per core | with bootstrap |" \
        "accept large / small / flip | state bytes | B/chain/dim | peak RSS MiB | ratio |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
    for entry in "${LINES[@]}"; do
        c=${entry%%|*} l=${entry#*|}
        run=$(kv "$l" run)
        [[ $run == pssmlt || $run == difference || $run == pair || $run == pt ]] || continue
        [[ $c == */sweep ]] && continue
        cu=$(kv "$l" compute_units)
        if [[ $run == pt ]]; then
            echo "| $c | pt (paths/s) | | $(kv "$l" paths) | $(mega "$(kv "$l" paths_per_s)") |" \
                "$(mega "$(kv "$l" paths_per_s)" "$cu") | | | | | $(kv "$l" peak_rss_mib) | |"
            continue
        fi
        if [[ $run == pssmlt ]]; then
            ratio="PSSMLT/PT $(kv "$l" mlt_over_pt)"
        else
            ratio="cost $(kv "$l" two_scene_cost)"
        fi
        echo "| $c | $run | $(kv "$l" chains) | $(kv "$l" mutations) |" \
            "$(mega "$(kv "$l" mutations_per_s)") | $(mega "$(kv "$l" mutations_per_s)" "$cu") |" \
            "$(mega "$(kv "$l" mutations_per_s_with_bootstrap)") |" \
            "$(kv "$l" acceptance_large) / $(kv "$l" acceptance_small) / $(kv "$l" acceptance_flip) |" \
            "$(kv "$l" state_bytes) | $(kv "$l" bytes_per_chain_dim) | $(kv "$l" peak_rss_mib) |" \
            "$ratio |"
    done
    echo
    echo "## Targets"
    echo
    echo "| case | PSSMLT / PT (>= 0.9) | two-scene cost (<= 1.15, worse of difference and pair) |"
    echo "|---|---|---|"
    for entry in "${LINES[@]}"; do
        c=${entry%%|*} l=${entry#*|}
        [[ $(kv "$l" run) == summary ]] || continue
        echo "| $c | $(kv "$l" mlt_over_pt) ($(kv "$l" mlt_over_pt_ok)) |" \
            "$(kv "$l" two_scene_cost) ($(kv "$l" two_scene_cost_ok)) |"
    done
    echo
    echo "## Chain-count sweep (Cornell box 256x256, single-scene PSSMLT, fixed total mutations)"
    echo
    echo "| chains | mutations | mutations/s | with bootstrap | PSSMLT/PT | state bytes |" \
        "accept large / small | peak RSS MiB |"
    echo "|---|---|---|---|---|---|---|---|"
    for entry in "${LINES[@]}"; do
        l=${entry#*|}
        [[ $(kv "$l" run) == sweep ]] || continue
        echo "| $(kv "$l" chains) | $(kv "$l" mutations) | $(mega "$(kv "$l" mutations_per_s)") |" \
            "$(mega "$(kv "$l" mutations_per_s_with_bootstrap)") | $(kv "$l" mlt_over_pt) |" \
            "$(kv "$l" state_bytes) | $(kv "$l" acceptance_large) / $(kv "$l" acceptance_small) |" \
            "$(kv "$l" peak_rss_mib) |"
    done
    echo
    echo "## NL-means and blend (bench_postprocess, best of 3)"
    echo
    echo "The NL-means filter of the 6 unique 3x3 covariance entries per pixel (OpenCL, 7x7 window,"
    echo "3x3 patch) and the host blend (assemble Σ, Cholesky solve, weights; one host thread)."
    echo
    echo "| resolution | NL-means s | NL-means pixels/s | blend s | blend pixels/s |"
    echo "|---|---|---|---|---|"
    for entry in "${LINES[@]}"; do
        l=${entry#*|}
        [[ $(kv "$l" run) == postprocess ]] || continue
        echo "| $(kv "$l" resolution) | $(kv "$l" nlm_seconds) | $(mega "$(kv "$l" nlm_pixels_per_s)") |" \
            "$(kv "$l" blend_seconds) | $(mega "$(kv "$l" blend_pixels_per_s)") |"
    done
    echo
    echo "## Commands and raw output"
    echo
    echo '```'
    for c in "${COMMANDS[@]}"; do echo "$c"; done
    echo
    for entry in "${LINES[@]}"; do echo "${entry#*|}"; done
    echo '```'
} >"$OUTPUT"
echo "run_throughput.sh: wrote $OUTPUT (${ELAPSED} s)" >&2
