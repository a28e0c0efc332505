#!/usr/bin/env bash
# The safety trade-off of the camera nodes' own silhouettes: false-negative volume (ground-truth
# occupied voxels that come out free), excess volume (occupied beyond the truth plus unknown
# beyond what ground-truth silhouettes leave unknown) and IoU, for the free-vote count k, the
# majority rule and the abstention rules, on the default sequence and the bench scenes, at octree
# depth $DEPTH (default 9). Each run's JSON report goes to OUT/; the markdown table of
# bench/README.md to OUT/safety_sweep.md. A report already in OUT/ is reused (delete it to rerun).
# Usage: [CONFIGS=sweep|tradeoff] [DEPTH=9] bench/safety_sweep.sh [build-dir] [out-dir] [scene...]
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
depth=${DEPTH:-9}
# name and options of each configuration. CONFIGS=sweep (default): the free votes, the majority
# and the abstention rules; CONFIGS=tradeoff: one row per silhouette source on every scene (ground
# truth, the paper's rule, the shipped defaults, the moving-texture options, and OpenCV's
# subtractors through the same server, with the paper's rule and with the shipped votes).
if [[ ${CONFIGS:-sweep} == tradeoff ]]; then
  configs=(
    "gt|--silhouettes gt --free-votes 1 --no-free-majority"
    "k1-none|--free-votes 1 --no-abstain --no-free-majority"
    "k2-all-majority|"
    "textures|--patterns 4 --blend-weight 0.125 --weight-gate-own"
    "mog2-k1|--silhouettes mog2 --free-votes 1 --no-free-majority"
    "mog2|--silhouettes mog2"
    "knn|--silhouettes knn"
    "cnt|--silhouettes cnt"
    "gsoc|--silhouettes gsoc"
  )
else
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
fi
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
    [[ -f "$out/$s-$name.json" ]] ||
      "$hg" reconstruct ${dataset:+--dataset "$dataset"} --depth "$depth" $opts --out "$out/$s-$name" \
        --report "$out/$s-$name.json" > "$out/$s-$name.log"
    reports+=("$out/$s-$name.json")
  done
done
python3 bench/make_safety_table.py "${reports[@]}" | tee "$out/safety_sweep.md"
