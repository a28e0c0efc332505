#!/usr/bin/env bash
# The safety trade-off of the camera nodes' own silhouettes: false-negative volume (ground-truth
# occupied voxels that come out free), excess volume (occupied beyond the truth plus unknown
# beyond what ground-truth silhouettes leave unknown) and IoU, for the free-vote count k, the
# majority rule and the abstention rules, on the default sequence and the bench scenes, at octree depth 9. Each run's
# JSON report goes to OUT/; the markdown table of bench/README.md to OUT/safety_sweep.md.
# Usage: bench/safety_sweep.sh [build-dir] [out-dir] [scene...]   (scenes: default standing ...)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-$build/bench-data/safety}
shift $(( $# > 2 ? 2 : $# ))
scenes=("$@")
[[ ${#scenes[@]} -gt 0 ]] || scenes=(default standing robot_front camouflage)
hg="$build/host/hullgraph"
data="$build/bench-data"
mkdir -p "$data" "$out"
# name and options of each configuration
configs=(
  "k1-none|--free-votes 1 --no-abstain --no-free-majority"
  "k2-none|--free-votes 2 --no-abstain --no-free-majority"
  "k1-prob|--free-votes 1 --dark-level 0 --clip-level 256 --no-free-majority"
  "k1-all|--free-votes 1 --no-free-majority"
  "k2-prob|--free-votes 2 --dark-level 0 --clip-level 256 --no-free-majority"
  "k2-all|--free-votes 2 --no-free-majority"
  "k2-all-majority|--free-votes 2"
  "k3-all-majority|--free-votes 3"
)
reports=()
for s in "${scenes[@]}"; do
  if [[ $s == default ]]; then
    dataset=""  # the cached default workcell at 960x540
  else
    dataset="$data/$s"
    [[ -f "$dataset/scene.json" ]] || "$hg" synth --scene "bench/scenes/$s.json" --out "$dataset"
  fi
  for c in "${configs[@]}"; do
    name=${c%%|*}
    opts=${c#*|}
    # shellcheck disable=SC2086
    "$hg" reconstruct ${dataset:+--dataset "$dataset"} $opts --out "$out/$s-$name" \
      --report "$out/$s-$name.json" > "$out/$s-$name.log"
    reports+=("$out/$s-$name.json")
  done
done
python3 bench/make_safety_table.py "${reports[@]}" | tee "$out/safety_sweep.md"
