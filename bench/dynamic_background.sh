#!/usr/bin/env bash
# Dynamic backgrounds (issue 15 item 7): the camera nodes' segmentation with the moving-texture
# options (blends, the own-output weight gate, four patterns) beside the defaults and OpenCV's
# MOG2, KNN, CNT and GSOC, on the two dynamic-background scenes and on the scenes without moving
# textures (where the options must not lose a person pixel). Datasets are generated once into
# build/bench-data/; one JSON report per run; the markdown table to OUT/dynamic_background.md.
# Usage: bench/dynamic_background.sh [build-dir] [out-dir] [scene...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-$build/bench-data/dynamic}
shift $(( $# > 2 ? 2 : $# ))
scenes=("$@")
[[ ${#scenes[@]} -gt 0 ]] || scenes=(curtain foliage_walls default standing robot_front camouflage)
hg="$build/host/hullgraph"
data="$build/bench-data"
mkdir -p "$out"
configs=(
  "defaults|--peers mog2,knn,cnt,gsoc,mog2-vt8,mog2-vt32,mog2-vt64"
  "gate|--weight-gate-own"
  "blend|--blend-weight 0.125"
  "k4|--patterns 4"
  "k4-gate-blend|--patterns 4 --weight-gate-own --blend-weight 0.125"
)
reports=()
for s in "${scenes[@]}"; do
  dataset="$data/$s"
  if [[ ! -f "$dataset/scene.json" ]]; then
    if [[ $s == default ]]; then  # the embedded scene at half size, as bench/segment_quality.sh has it
      "$hg" synth --width 960 --height 540 --out "$dataset" >/dev/null
    else
      "$hg" synth --scene "bench/scenes/$s.json" --out "$dataset" >/dev/null
    fi
  fi
  for c in "${configs[@]}"; do
    name=${c%%|*}
    opts=${c#*|}
    # shellcheck disable=SC2086
    "$hg" segment --dataset "$dataset" $opts --no-silhouettes --out "$out/$s-$name" \
      --report "$out/segment-$s-$name.json" > "$out/$s-$name.log"
    reports+=("$out/segment-$s-$name.json")
  done
done
python3 bench/make_segment_table.py "${reports[@]}" | tee "$out/dynamic_background.md"
