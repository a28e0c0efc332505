#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, build-fuzz/) and runs each for SECONDS
# (default 6: the CI smoke run) from a seed corpus of the project's own files: a small synthetic
# dataset's calibrations, scene, CSVs, frames and masks, a static occlusion file, the test OBJ
# and STL fixtures and a kernel cache entry. Findings (crash-*, leak-*, timeout-*) land in
# build-fuzz/findings/TARGET and fail the run.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-6}
shift || true
"./scripts/install-deps.sh"
if [[ ! -f build-fuzz/build.ninja ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DHG_FUZZ=ON -DHG_WERROR=OFF -DHG_BUILD_BENCH=OFF -DBUILD_TESTING=OFF >/dev/null
fi
cmake --build build-fuzz --target hg_fuzz --parallel "$(nproc)"
[[ -x build/host/hullgraph ]] || ./scripts/build.sh build >/dev/null
hg=build/host/hullgraph

seeds=build-fuzz/seeds
if [[ ! -d $seeds/png ]]; then
  rm -rf "$seeds" build-fuzz/seed-data && mkdir -p "$seeds"
  "$hg" synth --frames 2 --width 32 --height 18 --out build-fuzz/seed-data >/dev/null
  d=build-fuzz/seed-data
  HULLGRAPH_CACHE_DIR=build-fuzz/seed-cache "$hg" conformance --backend opencl --kernel util >/dev/null 2>&1 || true
  "$hg" static-occlusion --dataset "$d" --depth 4 --out build-fuzz/seed.hgso >/dev/null
  mkdir -p "$seeds"/{camera_yaml,scene_json,joints_csv,capsules_csv,png,mesh,static_occlusion,cache_entry}
  cp "$d"/cameras/*.yml "$seeds/camera_yaml/"
  cp /usr/share/doc/opencv-doc/examples/data/{left_intrinsics,stereo_calib}.yml "$seeds/camera_yaml/" 2>/dev/null || true
  cp "$d"/scene.json "$seeds/scene_json/"
  cp host/synth/default_scene.json "$seeds/scene_json/default.json"
  { printf '\x02'; cat "$d/robot/joints.csv"; } >"$seeds/joints_csv/joints"
  { printf '\x01'; cat "$d/gt/capsules.csv"; } >"$seeds/capsules_csv/capsules"
  cp "$d/frames/cam_00/000000.png" "$seeds/png/frame.png"
  cp "$d/gt/cam_00/000000_person.png" "$seeds/png/mask.png"
  cp "$d/gt/cam_00/000000_depth.png" "$seeds/png/depth.png"
  for f in tests/fixtures/*.obj; do [[ -f $f ]] && { printf '\x01'; cat "$f"; } >"$seeds/mesh/$(basename "$f")"; done
  for f in tests/fixtures/*.stl; do [[ -f $f ]] && { printf '\x00'; cat "$f"; } >"$seeds/mesh/$(basename "$f")"; done
  printf '\x01v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$seeds/mesh/tri.obj"
  printf '\x00solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' >"$seeds/mesh/tri.stl"
  cp build-fuzz/seed.hgso "$seeds/static_occlusion/"
  find build-fuzz/seed-cache -name '*.hgc' -size -200k -exec cp {} "$seeds/cache_entry/" \; 2>/dev/null || true
  printf 'x' >"$seeds/cache_entry/short"
fi

# The wire's seeds are committed (tests/fuzz/regressions/camera_message: messages, a request, a
# reply, a joint state written by the encoders); its generated-seed folder stays empty.
mkdir -p "$seeds/camera_message"

targets=("$@")
((${#targets[@]})) || targets=(camera_yaml scene_json joints_csv capsules_csv png mesh static_occlusion cache_entry camera_message)
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$t findings=build-fuzz/findings/$t
  mkdir -p "$corpus" "$findings"
  log=build-fuzz/fuzz_$t.log
  extra=()
  [[ -d tests/fuzz/regressions/$t ]] && extra=(tests/fuzz/regressions/$t)  # past findings, fixed
  mode=(-timeout=20)
  if [[ $t == camera_yaml ]]; then
    # OpenCV's YAML parser loops forever on some inputs; the CLI parses in a child process with a
    # 5 s limit, the target in-process (so the fuzzer sees its coverage). Fork mode lets the
    # fuzzer set such inputs aside (build-fuzz/findings/camera_yaml/timeout-*) and go on; a
    # crash still ends the run.
    mode=(-fork=1 -ignore_timeouts=1 -timeout=3)
  fi
  rc=0
  # Run inside the findings folder: fork mode's final merge writes some artifacts to the working
  # directory whatever -artifact_prefix says.
  root=$PWD
  (cd "$findings" && "$root/build-fuzz/tests/fuzz/fuzz_$t" "$root/$corpus" "$root/$seeds/$t" "${extra[@]/#/$root/}" \
    -max_total_time="$seconds" "${mode[@]}" -rss_limit_mb=4096 -max_len=65536 -artifact_prefix="$root/$findings/" \
    -print_final_stats=1) >"$log" 2>&1 || rc=$?
  # Fork mode exits with the timeout code when it set hangs aside; only crashes and OOMs count.
  # The last job's stats line is not always near the end: the final merge may print many
  # NEW_FUNC lines after it (CI stop 30 failed on that), so read the last one in the whole log.
  if [[ $rc -eq 70 && $t == camera_yaml ]] &&
    grep -Eo 'oom/timeout/crash: [0-9]+/[0-9]+/[0-9]+' "$log" | tail -1 | grep -Eq ': 0/[0-9]+/0$' &&
    ! find "$findings" -name 'crash-*' -o -name 'oom-*' -o -name 'leak-*' | grep -q .; then rc=0; fi
  if [[ $rc -eq 0 ]]; then
    runs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}' || true)
    [[ -n $runs ]] || runs=$(grep -Eo '^#[0-9]+' "$log" | tail -1 | tr -d '#' || true)
    hangs=$(find "$findings" -name 'timeout-*' | wc -l)
    echo "fuzz $t: $runs runs in ${seconds} s, $(grep -Eo 'cov: [0-9]+' "$log" | tail -1 || true), no crashes$( ((hangs)) && echo ", $hangs inputs that hang OpenCV's parser set aside")"
  else
    echo "fuzz $t: FINDING, see $log and $findings"
    tail -30 "$log"
    status=1
  fi
done
exit $status
