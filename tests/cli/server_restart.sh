#!/usr/bin/env bash
# `hullgraph server --rig` against camera nodes started on their own (issue 19). First eight
# lockstep nodes, camera 3's reading its frames from a folder (--images) instead of the dataset:
# the server's octree is the in-process one byte for byte. Then eight live nodes on loopback; a
# first server is killed mid-run, a second one takes over, and the nodes, which never stopped,
# serve it (ground-truth silhouettes: the server exits 1 on a freed voxel).
#   server_restart.sh HULLGRAPH OUT
set -euo pipefail
hg=$1 out=$2
rm -rf "$out"
mkdir -p "$out"
# 120 frames at 8 fps: 15 s of live sequence, room for the second server on a loaded machine.
"$hg" synth --frames 120 --width 64 --height 36 --out "$out/data" > "$out/synth.log"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done; wait 2> /dev/null || true; pids=(); }
trap cleanup EXIT
rig() {  # rig.json from the nodes' "listening on" lines, each camera's calibration file named; $1: a
  # camera given another camera's calibration (none: -1)
  for c in 0 1 2 3 4 5 6 7; do
    for i in $(seq 200); do grep -q "listening on" "$out/node$c.log" && break; sleep 0.1; done
  done
  python3 - "$out" "${1:--1}" <<'PY'
import json, re, sys
out, wrong = sys.argv[1], int(sys.argv[2])
eps = [re.search(r"listening on (\S+)", open(f"{out}/node{c}.log").read()).group(1) for c in range(8)]
cams = [{"endpoint": e, "calibration": f"data/cameras/cam_{(c + 1) % 8 if c == wrong else c:02d}.yml"} for c, e in enumerate(eps)]
json.dump({"cameras": cams}, open(f"{out}/rig.json", "w"))
PY
}

cp -r "$out/data/frames/cam_03" "$out/cam3-frames"
for c in 0 1 2 3 4 5 6 7; do
  extra=()
  [[ $c == 3 ]] && extra=(--images "$out/cam3-frames")
  "$hg" camera-node --camera $c --dataset "$out/data" --lockstep --listen "tcp://127.0.0.1:*" "${extra[@]}" \
    > "$out/node$c.log" 2>&1 &
  pids+=($!)
done
rig
"$hg" server --rig "$out/rig.json" --dataset "$out/data" --depth 6 --out "$out/lockstep" > "$out/lockstep.log" \
  || { echo "FAIL: the lockstep server exited $?"; cat "$out/lockstep.log"; exit 1; }
"$hg" reconstruct --dataset "$out/data" --depth 6 --out "$out/in" > "$out/in.log"
cmp "$out/in/octree.bt" "$out/lockstep/octree.bt" || { echo "FAIL: server --rig differs from in-process"; exit 1; }
echo "server --rig (lockstep, camera 3 from --images): octree equal to in-process"
cleanup
# Frame 0 four seconds from now on every node: room for eight to start and a server to connect.
epoch=$(python3 -c 'import time; print(f"{time.time() + 4:.3f}")')
for c in 0 1 2 3 4 5 6 7; do
  "$hg" camera-node --camera $c --dataset "$out/data" --silhouettes gt --listen "tcp://127.0.0.1:*" --epoch "$epoch" \
    > "$out/node$c.log" 2>&1 &
  pids+=($!)
done
rig
server=(server --rig "$out/rig.json" --dataset "$out/data" --depth 6 --silhouettes gt --live --pull-deadline-ms 150)
# The first server runs three seconds into the sequence, then goes (SIGKILL: no goodbye).
"$hg" "${server[@]}" --out "$out/first" > "$out/first.log" 2>&1 &
first=$!
sleep 7
kill -9 $first 2> /dev/null || true
wait $first 2> /dev/null || true
# The second server's rig file gives camera 6 camera 7's calibration: that node's every frame is
# refused (its calibration id differs) and it abstains.
rig 6
"$hg" "${server[@]}" --out "$out/second" --report "$out/second.json" > "$out/second.log" \
  || { echo "FAIL: the second server exited $?"; cat "$out/second.log"; exit 1; }
python3 - "$out/second.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
frames = [f["frame"] for f in r["per_frame"]]
cams = r["transport"]["cameras"]
used = [c["frames"] for c in cams]
if not frames or frames[0] < 8: print("FAIL: the second server did not start mid-sequence:", frames[:3]); sys.exit(1)
if min(used[:6] + used[7:]) < len(frames) // 2: print("FAIL: cameras left out of the second server's frames:", used); sys.exit(1)
if used[6] != 0 or cams[6]["rejected"] == 0 or "calibration" not in cams[6]["last_problem"]:
    print("FAIL: camera 6's node, with another calibration, was not refused:", cams[6]); sys.exit(1)
print(f"server restart: the second server took over at frame {frames[0]}, {len(frames)} frames, cameras used {used}; "
      f"camera 6 refused {cams[6]['rejected']} times ({cams[6]['last_problem']})")
PY
