#!/usr/bin/env bash
# gallery.sh: renders the README's pictures into bench/results/ (PNG previews; the EXRs stay in a
# temporary folder) and prints each command's wall time: the bundled Cornell box (source, a gold
# re-render, its difference, PSSMLT), and each shared scene (veach-mis, Bitterli's Cornell box,
# coffee, and a re-render of coffee with its orange plastic turned to copper).
#
#   BUILD_DIR=build bench/gallery.sh
#   ONLY="coffee coffee-copper-ours" bench/gallery.sh
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BIN=${BUILD_DIR:-$ROOT/build}/mltedit
[[ -x $BIN ]] || { echo "gallery.sh: $BIN is missing: build first" >&2; exit 1; }
OUT=$ROOT/bench/results
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
S=$ROOT/scenes/cornell-box/scene.pbrt
E=$ROOT/scenes/cornell-box/edits/tallbox-gold.pbrt
SHARED=${SCENES_DIR:-$ROOT/../shared/scenes}
VEACH=$SHARED/veach-mis/scene-v4.pbrt
COFFEE=$SHARED/coffee/scene-v4.pbrt
CORNELL_V4=$SHARED/cornell-box/scene-v4.pbrt

# ONLY="name ..." renders just those pictures (a re-render also needs its source's name).
ONLY=${ONLY:-}
run() { # run NAME ARGS...: renders into $TMP/NAME.exr and keeps the PNG
    local name=$1
    shift
    [[ -z $ONLY || " $ONLY " == *" $name "* ]] || return 0
    local t0=$SECONDS
    "$BIN" "$@" -q -o "$TMP/$name.exr"
    cp "$TMP/$name.png" "$OUT/$name.png"
    echo "$name: $((SECONDS - t0)) s: mltedit $*"
}
run cornell-source render "$S" --spp 1024
run cornell-gold-ours rerender "$S" --edit "$E" --source "$TMP/cornell-source.exr"
run cornell-gold-difference render "$S" --edit "$E" --integrator difference --spp 128
run cornell-gold-pssmlt render "$S" --edit "$E" --integrator pssmlt --spp 256
run veach-mis render "$VEACH" --resolution 640x360 --spp 256
run cornell-box-v4 render "$CORNELL_V4" --resolution 256x256 --spp 256
run coffee render "$COFFEE" --resolution 320x400 --spp 256
run coffee-copper-ours rerender "$COFFEE" --edit "$ROOT/scenes/coffee/edit-orange-to-copper.pbrt" \
    --resolution 320x400 --spp 256 --source "$TMP/coffee.exr"
