#!/usr/bin/env bash
# The main job: build, list the backends, and reconstruct the default synthetic workcell (every
# camera node's segmentation, the server's occlusion stage and octree update, frame by frame,
# scored against the ground truth). Then each stage on its own: quadtrees of a generated
# 1920x1080 mask sequence, a preview of the workcell, and a short quarter-size dataset through
# occlusion, segmentation and the octree on every available backend (JSON reports, PNG
# previews and octrees in build/reports/).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh build
mkdir -p build/reports
./build/host/hullgraph devices --report build/reports/devices.json
# The default workcell (generated once at 960x540, 120 frames, and cached), octree depth 9.
./build/host/hullgraph reconstruct --out build/reports/reconstruct-default \
  --report build/reports/reconstruct-default.json
# The whole system in the closed loop: 15 s of the default cell, planners driving the robot.
./build/host/hullgraph run --width 480 --height 270 --quiet --out build/reports/run --report build/reports/run.json
for backend in cpu vulkan opencl; do
  if ./build/host/hullgraph devices | grep -q "^$backend *available"; then
    ./build/host/hullgraph quadtree --backend "$backend" --width 1920 --height 1080 --frames 30 \
      --report "build/reports/quadtree-$backend.json" --preview "build/reports/quadtree-$backend.png"
  fi
done
# The default synthetic workcell from all eight cameras at full HD, with its ground truth.
./build/host/hullgraph synth --preview build/reports/workcell.png --preview-frame 80 \
  --report build/reports/synth.json
# The first seven seconds of the default sequence at quarter size (the start-up, then the worker
# walking in), then the server's occlusion stage on it: robot masks (conservative, checked
# against the ground truth) and the static occlusion octree.
./build/host/hullgraph synth --width 480 --height 270 --frames 56 --out build/reports/dataset \
  --report build/reports/synth-dataset.json
./build/host/hullgraph static-occlusion --dataset build/reports/dataset --depth 8 \
  --out build/reports/static-occlusion.hgso --report build/reports/static-occlusion.json
for backend in cpu vulkan opencl; do
  if ./build/host/hullgraph devices | grep -q "^$backend *available"; then
    ./build/host/hullgraph occlusion --dataset build/reports/dataset --backend "$backend" \
      --static build/reports/static-occlusion.hgso --out "build/reports/occlusion-$backend" \
      --report "build/reports/occlusion-$backend.json"
  fi
done
# The camera nodes' segmentation of the same frames on every backend, scored against the ground
# truth beside OpenCV's MOG2 and KNN; then OpenCV's vtest.avi (no calibration, no ground truth).
for backend in cpu vulkan opencl; do
  if ./build/host/hullgraph devices | grep -q "^$backend *available"; then
    ./build/host/hullgraph segment --dataset build/reports/dataset --backend "$backend" --peers mog2,knn \
      --out "build/reports/segment-$backend" --report "build/reports/segment-$backend.json"
  fi
done
vtest=/usr/share/doc/opencv-doc/examples/data/vtest.avi
if [[ -f "$vtest" ]]; then
  ./build/host/hullgraph segment --video "$vtest" --frames 300 --peers mog2 --no-silhouettes \
    --out build/reports/segment-vtest --report build/reports/segment-vtest.json
fi
# The server's octree of dynamic obstacles from the same frames: from ground-truth silhouettes
# (no occupied voxel may come out free, else exit 1), then from the camera nodes' own on every
# backend, scored against the ground truth.
./build/host/hullgraph reconstruct --dataset build/reports/dataset --depth 8 --silhouettes gt \
  --out build/reports/reconstruct-gt --report build/reports/reconstruct-gt.json
for backend in cpu vulkan opencl; do
  if ./build/host/hullgraph devices | grep -q "^$backend *available"; then
    ./build/host/hullgraph reconstruct --dataset build/reports/dataset --depth 8 --backend "$backend" \
      --out "build/reports/reconstruct-$backend" --report "build/reports/reconstruct-$backend.json"
  fi
done
# The same on camera node processes pulled over ZeroMQ on loopback, in lockstep: the octree must
# be the in-process one byte for byte; then live, nodes at their own pace with the time rule.
./build/host/hullgraph reconstruct --dataset build/reports/dataset --depth 8 --distributed \
  --out build/reports/reconstruct-distributed --report build/reports/reconstruct-distributed.json
cmp build/reports/reconstruct-cpu/octree.bt build/reports/reconstruct-distributed/octree.bt
./build/host/hullgraph reconstruct --dataset build/reports/dataset --depth 8 --distributed --live --silhouettes gt \
  --out build/reports/reconstruct-live --report build/reports/reconstruct-live.json
# The offline B-Rep capture (paper 000 section 2.1): a hand-held depth sweep of the default cell
# (640x480, sensor noise, a phone's tracking drift), fused into planar B-Reps, aligned to the
# cell and the robot, scored against the ground truth; then the default sequence reconstructed
# on the captured B-Reps in place of the scene's (ground-truth silhouettes: exit 1 if any
# occupied voxel comes out free).
./build/host/hullgraph synth --frames 1 --out build/reports/sweep-cell --sweep 120 \
  --report build/reports/synth-sweep.json
./build/host/hullgraph capture --sweep build/reports/sweep-cell/sweep --out build/reports/capture/captured.obj \
  --preview build/reports/capture/captured.png --preview-every 40 --report build/reports/capture.json
./build/host/hullgraph reconstruct --silhouettes gt --static-breps build/reports/capture/captured.json \
  --out build/reports/reconstruct-captured --report build/reports/reconstruct-captured.json
