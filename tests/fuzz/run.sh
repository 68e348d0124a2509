#!/usr/bin/env bash
# tests/fuzz/run.sh BUILD_DIR SECONDS [JOBS]: builds the libFuzzer targets of tests/fuzz with
# clang into BUILD_DIR (incremental), then fuzzes each for SECONDS from a scratch copy of the
# committed seed corpus (libFuzzer adds what it finds to its first corpus folder: never the
# repository's). A crash, sanitizer report, timeout (10 s an input) or out-of-memory (2 GiB)
# fails the run and prints the input that caused it, in hex. Exit 77 (CTest: skipped) when no
# clang with libFuzzer is installed (setup.sh installs clang and libclang-rt-14-dev).
#
# The suite runs it for 25 s a target; a longer run (bench/README.md) takes, e.g., 1800.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$1
seconds=$2
cxx=""
for c in clang++-14 clang++ clang++-15 clang++-16; do
    command -v "$c" >/dev/null && { cxx=$(command -v "$c"); break; }
done
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
probe() {
    printf '#include <cstddef>\n#include <cstdint>\nextern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n' \
        >"$scratch/probe.cpp"
    "$cxx" -fsanitize=fuzzer,address "$scratch/probe.cpp" -o "$scratch/probe" 2>/dev/null
}
if [ -z "$cxx" ] || ! probe; then
    echo "fuzz: SKIPPED: no clang++ with libFuzzer (apt-get install clang libclang-rt-14-dev)"
    exit 77
fi
cmake -S "$here" -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j"${3:-2}" >/dev/null

# Files the scene corpus names by relative path: a mesh and a texture.
mkdir -p "$scratch/res"
cp "$here/corpus/ply/"tri-ascii.ply "$scratch/res/mesh.ply"
cp "$here/corpus/res/"* "$scratch/res/"
status=0
for target in scene ply; do
    mkdir -p "$scratch/$target-corpus"
    cp "$here/corpus/$target/"* "$scratch/$target-corpus/"
    log="$scratch/$target.log"
    if ! LSAN_OPTIONS="suppressions=$here/lsan.supp" FUZZ_SCENE_DIR="$scratch/res" \
        TMPDIR="$scratch" "$build/fuzz_$target" \
        "$scratch/$target-corpus" -max_total_time="$seconds" -max_len=16384 -timeout=10 \
        -rss_limit_mb=2048 -artifact_prefix="$scratch/$target-" -print_final_stats=1 \
        >"$log" 2>&1; then
        status=1
        echo "fuzz_$target: FAILED"
        grep -E "ERROR|SUMMARY|==[0-9]+==|deadly|timeout|out-of-memory|uncaught|terminate" "$log" | head -20
        for a in "$scratch/$target-"*; do
            [ -f "$a" ] || continue
            echo "input $(basename "$a") ($(stat -c %s "$a") bytes):"
            xxd "$a" | head -40
        done
    fi
    runs=$(grep -Eo "stat::number_of_executed_units: *[0-9]+" "$log" | grep -Eo "[0-9]+$" || echo "?")
    echo "fuzz_$target: $runs inputs in ${seconds} s, corpus $(ls "$scratch/$target-corpus" | wc -l) files"
done
exit $status
