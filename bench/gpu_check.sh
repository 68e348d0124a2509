#!/usr/bin/env bash
# bench/gpu_check.sh [OUT_DIR]: the device checks of issue 14 on a second OpenCL device, in one
# short run, for a machine with a GPU (the `run` tool's lent NVIDIA machine) or any other device.
#
#   MLTEDIT_GPU=NVIDIA bench/gpu_check.sh "$OUT"
#
# - builds mltedit, test_devices and the throughput benches into build-gpu/ (the machine needs
#   setup.sh's packages; a lent machine cannot reach apt, so carry a build made on the same
#   Debian image instead: carry=["build-gpu"] and skip the build with NO_BUILD=1);
# - lists the devices (`mltedit devices`);
# - runs test_devices against MLTEDIT_GPU (an index or a name substring, as --device takes):
#   block t-tests of that device's path tracing, PSSMLT, difference chain and rerender against
#   PoCL's, and run-after-run bit identity of the chains;
# - measures path-tracing and chain throughput on PoCL and on the device, interleaved, at the
#   bench's standard Cornell box size (bench_pathtrace, bench_mlt), 3 repeats each, medians.
# Everything goes to OUT_DIR (default bench-gpu-out/), for bench/results/devices.md. Nothing in CI
# runs this script.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-${OUT:-bench-gpu-out}}
gpu=${MLTEDIT_GPU:-NVIDIA}
mkdir -p "$out"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
export MLTEDIT_CACHE_DIR=$scratch POCL_CACHE_DIR=$scratch/pocl
if [ -z "${NO_BUILD:-}" ]; then
    cmake -S . -B build-gpu -DCMAKE_BUILD_TYPE=Release >"$out/cmake.log" 2>&1
    cmake --build build-gpu -j"$(nproc)" --target mltedit test_devices bench_pathtrace bench_mlt \
        >"$out/build.log" 2>&1
fi
b=build-gpu
nvidia-smi >"$out/nvidia-smi.txt" 2>&1 || true
"$b/mltedit" devices | tee "$out/devices.txt"
MLTEDIT_SECOND_DEVICE=$gpu "$b/test_devices" -s -r compact >"$out/test_devices.txt" 2>&1 || true
tail -3 "$out/test_devices.txt"
box=../shared/scenes/cornell-box/scene-v4.pbrt
[ -f "$box" ] || box=scenes/cornell-box/scene.pbrt
for round in 1 2 3; do
    for dev in "" "$gpu"; do
        "$b/bench_pathtrace" "$box" --resolution 256x256 --spp 64 --maxdepth 5 \
            ${dev:+--device "$dev"} | tee -a "$out/pathtrace.txt"
        "$b/bench_mlt" "$box" --resolution 256x256 --spp 16 --maxdepth 5 \
            ${dev:+--device "$dev"} | tee -a "$out/mlt.txt"
    done
done
echo "gpu_check: results in $out"
