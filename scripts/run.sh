#!/usr/bin/env bash
# The main job: build, list the backends, build quadtrees of a generated 1920x1080 mask
# sequence on every available backend with per-pass timings, and preview the default synthetic
# workcell (JSON reports and PNG previews in build/reports/).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh build
mkdir -p build/reports
./build/host/hullgraph devices --report build/reports/devices.json
for backend in cpu vulkan opencl; do
  if ./build/host/hullgraph devices | grep -q "^$backend *available"; then
    ./build/host/hullgraph quadtree --backend "$backend" --width 1920 --height 1080 --frames 30 \
      --report "build/reports/quadtree-$backend.json" --preview "build/reports/quadtree-$backend.png"
  fi
done
# The default synthetic workcell from all eight cameras at full HD, with its ground truth.
./build/host/hullgraph synth --preview build/reports/workcell.png --preview-frame 56 \
  --report build/reports/synth.json
