#!/usr/bin/env bash
# The server on whole sequences (issue 16): every frame of a scene replayed through the camera
# nodes (or ground-truth silhouettes) and the server, at $WIDTH x $HEIGHT (default 1920x1080),
# octree depth $DEPTH (default 9), on the CPU backend; the per-frame distribution (p50, p95, max)
# of the server's time (robot occlusion masks and octree levels) and of the nodes checked, where
# the work went, and the accuracy. Datasets are generated once into $build/bench-data/seq-*; each
# run's report goes to OUT/ and is reused when present (delete it to rerun); the markdown table
# of bench/README.md goes to OUT/whole_sequence.md.
# Usage: [WIDTH=1920 HEIGHT=1080] [DEPTH=9] [SILHOUETTES="gt segment"] bench/whole_sequence.sh \
#        [build-dir] [out-dir] [scene...]   (scenes: default, two_workers, standing, robot_front)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-$build/bench-data/sequence}
shift $(( $# > 2 ? 2 : $# ))
scenes=("$@")
[[ ${#scenes[@]} -gt 0 ]] || scenes=(default two_workers standing robot_front)
width=${WIDTH:-1920}
height=${HEIGHT:-1080}
depth=${DEPTH:-9}
hg="$build/host/hullgraph"
mkdir -p "$build/bench-data" "$out"
reports=()
for s in "${scenes[@]}"; do
  dataset="$build/bench-data/seq-$s-${width}x$height"
  if [[ ! -f "$dataset/scene.json" ]]; then
    scene=()
    [[ $s == default ]] || scene=(--scene "bench/scenes/$s.json")
    "$hg" synth "${scene[@]}" --width "$width" --height "$height" --out "$dataset"
  fi
  for sil in ${SILHOUETTES:-gt segment}; do
    report="$out/$s-${width}x$height-d$depth-$sil.json"
    [[ -f "$report" ]] ||
      "$hg" reconstruct --dataset "$dataset" --depth "$depth" --silhouettes "$sil" \
        --out "$out/$s-$sil" --report "$report"
    reports+=("$report")
  done
done
python3 bench/make_sequence_table.py "${reports[@]}" | tee "$out/whole_sequence.md"
