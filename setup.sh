#!/usr/bin/env bash
# setup.sh: installs what is missing (Debian 12 packages only), builds mltedit, then runs one job.
#
#   ./setup.sh demo    re-render the bundled Cornell box with a gold tall box
#                      -> out/cornell-box-gold.exr and .png                          (README command 1)
#   ./setup.sh test    run the test suite, then the benchmark guard bench/quality.py --quick
#                                                                                     (README command 2)
#   ./setup.sh build   install and build only
#
# Idempotent: packages already installed are not touched, and the build is incremental.
set -euo pipefail
cd "$(dirname "$0")"

# mesa-opencl-icd: rusticl, the second OpenCL implementation the tests run on (test_devices);
# clang and libclang-rt-14-dev: the OpenCL C front-end checks and the fuzzers (tests/fuzz).
# openmpi-bin and libopenmpi-dev: `mpirun -np N mltedit ...` (issue 16; optional at build time).
PACKAGES=(cmake make g++ clang libclang-rt-14-dev pkg-config pocl-opencl-icd mesa-opencl-icd
          openmpi-bin libopenmpi-dev
          ocl-icd-opencl-dev opencl-c-headers opencl-clhpp-headers clinfo libopenmesh-dev
          libopenexr-dev libimath-dev catch2 libstb-dev libcli11-dev libfmt-dev python3)

install_missing() {
    local missing=()
    for p in "${PACKAGES[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    echo "setup.sh: installing ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build build -j"$(nproc)"
}

case "${1:-}" in
demo)
    install_missing
    build
    mkdir -p out
    # The source image of S is path traced at 1024 spp on the first run and cached.
    ./build/mltedit rerender scenes/cornell-box/scene.pbrt \
        --edit scenes/cornell-box/edits/tallbox-gold.pbrt --source-spp 1024 \
        -o out/cornell-box-gold.exr
    ;;
test)
    install_missing
    build
    (cd build && ctest --output-on-failure --timeout 900 -j2)
    # The methods' ordering on the committed 64x64 references (bench/README.md, "The CI guard"),
    # with kernel caches in a scratch folder like the tests'.
    scratch=$(mktemp -d)
    trap 'rm -rf "$scratch"' EXIT
    MLTEDIT_CACHE_DIR=$scratch POCL_CACHE_DIR=$scratch/pocl \
        bench/quality.py --quick --build build
    ;;
build)
    install_missing
    build
    ;;
*)
    echo "usage: $0 demo|test|build" >&2
    exit 2
    ;;
esac
