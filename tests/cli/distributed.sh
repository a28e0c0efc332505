#!/usr/bin/env bash
# reconstruct --distributed against the in-process run (issue 19): in lockstep the camera node
# processes' octree is the in-process one, byte for byte; with nodes killed, restarted and
# stalled mid-run (ground-truth silhouettes, so `reconstruct` itself exits 1 on any freed occupied
# voxel) the run goes on, the lost cameras abstain and come back.
#   distributed.sh HULLGRAPH OUT
set -euo pipefail
hg=$1 out=$2
rm -rf "$out"
mkdir -p "$out"
# The default cell at 64x36, 56 frames: start-up, then the worker walks in (from frame 40).
"$hg" synth --frames 56 --width 64 --height 36 --out "$out/data" > "$out/synth.log"
common=(reconstruct --dataset "$out/data" --depth 6)

"$hg" "${common[@]}" --out "$out/in" > "$out/in.log"
"$hg" "${common[@]}" --distributed --out "$out/dist" --report "$out/dist.json" > "$out/dist.log"
cmp "$out/in/octree.bt" "$out/dist/octree.bt" || { echo "FAIL: the distributed octree differs from the in-process one"; exit 1; }
grep -q "frames used per camera: 56 56 56 56 56 56 56 56" "$out/dist.log" || { echo "FAIL: not every frame of every camera was used"; cat "$out/dist.log"; exit 1; }

# Faults while the worker is in the cell. Camera 2: SIGKILL before frame 42, restarted before
# 47. Camera 5: stalled (SIGSTOP) before 44, resumed before 46; the pull deadline (250 ms) and
# the heartbeat find it.
"$hg" "${common[@]}" --silhouettes gt --distributed --pull-deadline-ms 250 \
  --inject-fault kill:2@42 --inject-fault restart:2@47 --inject-fault stall:5@44 --inject-fault resume:5@46 \
  --out "$out/faults" --report "$out/faults.json" > "$out/faults.log" || { echo "FAIL: the fault run exited $?"; cat "$out/faults.log"; exit 1; }
python3 - "$out/faults.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
absent = {f["frame"]: {a["camera"]: a["why"] for a in f["transport"]["absent"]} for f in r["per_frame"]}
def fail(msg):
    print("FAIL:", msg); print(json.dumps(absent)); sys.exit(1)
for f in range(42, 47):
    if absent[f].get(2) != "unreachable": fail(f"camera 2 not reported dead at frame {f}")
for f in range(47, 56):
    if 2 in absent[f]: fail(f"camera 2 did not rejoin at frame {f}")
for f in (44, 45):
    if absent[f].get(5) not in ("timeout", "unreachable"): fail(f"stalled camera 5 not absent at frame {f}")
if any(5 in absent[f] for f in range(48, 56)): fail("camera 5 did not come back")
if max(f["truth_m3"] for f in r["per_frame"]) <= 0: fail("no worker in the frames: the test would prove nothing")
if any(c not in (2, 5) for f in absent for c in absent[f] if f > 0): fail("a healthy camera was absent")
if r["accuracy"]["max_false_negative_m3_all_frames"] != 0: fail("an occupied voxel came out free")
print("distributed: octree equal to in-process; faults: camera 2 dead 42-46, back at 47; camera 5 stalled 44-45, back by 48; no voxel freed")
PY

# Live: the nodes at the dataset's 8 fps on the wall clock. Camera 3's node serves every result
# 20 ms after capture (inside the 150 ms deadline: used), camera 6's a second late (never in time:
# it abstains, and its old frames are never combined with the others' new ones).
"$hg" "${common[@]}" --silhouettes gt --distributed --live --pull-deadline-ms 150 --node-delay 3:20 --node-delay 6:1000 \
  --out "$out/live" --report "$out/live.json" > "$out/live.log" || { echo "FAIL: the live run exited $?"; cat "$out/live.log"; exit 1; }
python3 - "$out/live.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
t = r["transport"]
used = {c["camera"]: c["frames"] for c in t["cameras"]}
frames = len(r["per_frame"])
def fail(msg):
    print("FAIL:", msg); print(json.dumps(t)); sys.exit(1)
if used[6] != 0: fail("camera 6, a second late, was combined with the others")
if used[3] < frames // 2: fail("camera 3, 20 ms late, was left out of most frames")
if t["capture_spread_ms"]["max"] > t["tolerance_ms"]: fail("capture times further apart than the tolerance were combined")
if r["accuracy"]["max_false_negative_m3_all_frames"] != 0: fail("an occupied voxel came out free")
print(f"live: {frames} frames, camera 3 (20 ms late) in {used[3]}, camera 6 (1 s late) in none, no voxel freed")
PY
