#!/usr/bin/env bash
# hostile_inputs.sh HULLGRAPH DATASET WORKDIR CASE: one repro of issue 14's hostile-input round.
# Each case breaks one thing the way a new or careless user would and checks that hullgraph
# answers with exit code 2 and exactly one line on stderr naming the problem (or does the right
# thing), and that no earlier output is damaged.
set -u
hg=$1 good=$2 work=$3 case=$4
dir="$work/$case"
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL $case: $*"; exit 1; }

# expect_error REGEX -- COMMAND...: exit 2, one line on stderr matching REGEX.
expect_error() {
  local regex=$1
  shift 2
  local err rc
  err=$("$@" 2>&1 >/dev/null)
  rc=$?
  [[ $rc -eq 2 ]] || fail "exit $rc (want 2): $err"
  [[ $(printf '%s\n' "$err" | wc -l) -eq 1 ]] || fail "stderr is not one line: $err"
  grep -Eq -- "$regex" <<<"$err" || fail "stderr does not match $regex: $err"
  echo "ok   $case: $err"
}
copy() { cp -r "$good" "$dir/d"; }
set_yaml_vector() {  # file key values: rewrites the data of one !!opencv-matrix key
  python3 - "$@" <<'PY'
import re, sys
path, key, values = sys.argv[1], sys.argv[2], sys.argv[3]
s = open(path).read()
s = re.sub(r'(%s: !!opencv-matrix.*?data: )\[[^\]]*\]' % key, r'\g<1>[ %s ]' % values, s, flags=re.S)
open(path, 'w').write(s)
PY
}
edit_scene() {  # python statement on d (the scene JSON)
  python3 -c "import json,sys; p='$dir/d/scene.json'; d=json.load(open(p)); $1; json.dump(d, open(p,'w'))"
}

case $case in
  corrupt_kernel_cache)  # defect 1, end to end (the unit tests cover truncation and FIFOs each)
    export HULLGRAPH_CACHE_DIR=$dir/cache
    "$hg" conformance --backend opencl --kernel quadtree >/dev/null 2>&1 || fail "first run failed"
    entries=("$dir"/cache/opencl/*.hgc)
    [[ -f ${entries[0]} ]] || fail "the first run left no cache entry to damage"
    for f in "${entries[@]}"; do truncate -s 40000 "$f"; done
    out=$("$hg" conformance --backend opencl --kernel quadtree 2>&1)
    rc=$?
    [[ $rc -eq 0 ]] || fail "exit $rc after truncating the cache: $out"
    grep -q "warning: dropped kernel cache entry" <<<"$out" || fail "no warning: $out"
    for f in "$dir"/cache/opencl/*.hgc; do rm -f "$f"; mkfifo "$f"; done
    timeout 120 "$hg" conformance --backend opencl --kernel quadtree >/dev/null 2>&1 || fail "FIFO in the cache: exit $?"
    echo "ok   $case" ;;
  far_camera)  # defect 2
    copy
    set_yaml_vector "$dir/d/cameras/cam_03.yml" translation_vector "1e19, 0., 0."
    expect_error "cam_03.*outside the cell" -- "$hg" dataset "$dir/d"
    expect_error "outside the cell" -- "$hg" reconstruct --dataset "$dir/d" --out "$dir/r" --silhouettes gt
    expect_error "outside the cell" -- "$hg" static-occlusion --dataset "$dir/d" --out "$dir/so.hgso" ;;
  nested_yaml)  # defect 3
    copy
    { printf '%%YAML:1.0\n---\nimage_width: '; head -c 50000 /dev/zero | tr '\0' '['; echo; } >"$dir/d/cameras/cam_00.yml"
    expect_error "cam_00\.yml.*nested deeper" -- "$hg" dataset "$dir/d" ;;
  concurrent_out)  # defect 4: a second run into a folder in use is refused, the first's files stay whole
    mkdir -p "$dir/out"
    "$hg" reconstruct --dataset "$good" --out "$dir/out" --silhouettes gt --depth 7 >/dev/null 2>&1 || fail "first run failed"
    sum=$(cd "$dir/out" && sha256sum octree.ply octree.bt)
    flock "$dir/out/.hullgraph-lock" sleep 60 >/dev/null 2>&1 &
    holder=$!
    for _ in $(seq 50); do flock -n "$dir/out/.hullgraph-lock" true || break; sleep 0.1; done
    expect_error "in use by another hullgraph run" -- "$hg" reconstruct --dataset "$good" --out "$dir/out" --silhouettes gt --depth 7
    kill $(pgrep -P $holder) $holder 2>/dev/null; wait $holder 2>/dev/null
    [[ $(cd "$dir/out" && sha256sum octree.ply octree.bt) == "$sum" ]] || fail "earlier output changed" ;;
  full_disk_rerun)  # defect 4: a re-run that cannot write leaves the earlier output as it was
    "$hg" reconstruct --dataset "$good" --out "$dir/out" --silhouettes gt --depth 7 >/dev/null 2>&1 || fail "first run failed"
    sum=$(cd "$dir/out" && sha256sum octree.ply octree.bt preview.png)
    # A file-size limit stands in for a full disk: writes past 8 KiB fail with EFBIG.
    err=$(trap '' XFSZ; ulimit -f 8; "$hg" reconstruct --dataset "$good" --out "$dir/out" --silhouettes gt --depth 7 2>&1 >/dev/null)
    rc=$?
    [[ $rc -eq 2 ]] || fail "exit $rc: $err"
    grep -q "cannot write (File too large)" <<<"$err" || fail "unexpected error: $err"
    [[ $(cd "$dir/out" && sha256sum octree.ply octree.bt preview.png) == "$sum" ]] || fail "earlier output damaged"
    ls "$dir/out" | grep -q tmp && fail "temporary files left: $(ls "$dir/out")"
    echo "ok   $case: $err" ;;
  huge_cell)  # defect 5
    copy
    edit_scene "d['cell']={'min':[-1e308,-1e308,0],'max':[1e308,1e308,2.5]}"
    expect_error "cell.*(at most|out of range)" -- "$hg" dataset "$dir/d" ;;
  write_errors)  # defect 6
    expect_error "/dev/full: cannot write \(No space left on device\)" -- "$hg" devices --report /dev/full
    expect_error "/dev/full: cannot write \(No space left on device\)" -- "$hg" dataset "$good" --quick --report /dev/full
    expect_error "/dev/full: cannot write \(No space left on device\)" -- "$hg" quadtree --width 9 --height 9 --frames 1 --dot /dev/full
    expect_error "/dev/full: cannot write \(No space left on device\)" -- "$hg" synth --frames 1 --width 16 --height 9 --out "$dir/s" --report /dev/full ;;
  duplicate_camera_name)  # defect 7
    copy
    sed -i 's/^camera_name: .*/camera_name: cam_04/' "$dir/d/cameras/cam_02.yml"
    expect_error "same name" -- "$hg" dataset "$dir/d"
    expect_error "same name" -- "$hg" reconstruct --dataset "$dir/d" --out "$dir/r" --silhouettes gt ;;
  size_guards)  # defect 8
    expect_error "--depth: .*not in range 1 to 11" -- "$hg" reconstruct --dataset "$good" --depth 12 --out "$dir/r"
    copy
    python3 - "$dir/d/frames/cam_01/000000.png" <<'PY'
import struct, sys, zlib
p = sys.argv[1]; b = bytearray(open(p, 'rb').read())
b[16:24] = struct.pack('>II', 30000, 30000)
b[29:33] = struct.pack('>I', zlib.crc32(bytes(b[12:29])))
open(p, 'wb').write(b)
PY
    expect_error "30000x30000" -- "$hg" dataset --quick "$dir/d"
    expect_error "width: .*not in range" -- "$hg" synth --width 16384 --height 16 --frames 1 --out "$dir/s" ;;
  exit_codes)  # defect 9
    copy
    sed -i 's/"fps": [0-9.]*/"fps": 1e999/' "$dir/d/scene.json"
    grep -q 1e999 "$dir/d/scene.json" || fail "could not edit the scene"
    expect_error "scene\.json: not valid JSON" -- "$hg" dataset "$dir/d"
    expect_error "is a folder" -- "$hg" synth --scene "$dir" --out "$dir/s" ;;
  synth_stale_files)  # defect 10
    "$hg" synth --frames 3 --width 32 --height 18 --out "$dir/s" >/dev/null || fail "first synth failed"
    "$hg" synth --frames 2 --width 32 --height 18 --no-gt --out "$dir/s" >/dev/null || fail "second synth failed"
    [[ -e "$dir/s/gt" || -e "$dir/s/frames/cam_00/000002.png" ]] && fail "stale files kept: $(ls -R "$dir/s" | head)"
    "$hg" dataset "$dir/s" | grep -q "2 frames.*ground truth: no" || fail "dataset does not describe the new scene"
    mkdir -p "$dir/mine" && echo keep >"$dir/mine/notes.txt"
    expect_error "not a hullgraph dataset" -- "$hg" synth --frames 1 --width 16 --height 9 --out "$dir/mine"
    [[ $(cat "$dir/mine/notes.txt") == keep ]] || fail "a foreign folder was touched" ;;
  dataset_contents)  # defect 11
    copy; head -c 200 "$good/frames/cam_02/000001.png" >"$dir/d/frames/cam_02/000001.png"
    expect_error "cam_02/000001\.png" -- "$hg" dataset "$dir/d"
    rm -rf "$dir/d"; copy; rm "$dir/d/gt/cam_01/000001_person.png"
    expect_error "000001_person\.png.*missing" -- "$hg" dataset --quick "$dir/d"
    rm -rf "$dir/d"; copy; sed -i '3s/^\([^,]*,[^,]*\),[^,]*/\1,7.5/' "$dir/d/robot/joints.csv"
    expect_error "joints\.csv.*outside the joint's limits" -- "$hg" dataset --quick "$dir/d"
    rm -rf "$dir/d"; copy; echo "0,0,head,1,2,x,4,5,6,0.1" >>"$dir/d/gt/capsules.csv"
    expect_error "capsules\.csv.*line" -- "$hg" dataset "$dir/d" ;;
  one_line_stderr)  # defect 12
    out=$("$hg" reconstruct --dataset "$good" --out "$dir/r" --silhouettes gt --depth 6 2>&1 >/dev/null)
    [[ $? -eq 0 && -z "$out" ]] || fail "a successful reconstruct wrote to stderr: $out"
    mkdir -p "$dir/img" && head -c 300 "$good/frames/cam_00/000000.png" >"$dir/img/000000.png"
    expect_error "000000\.png: cannot decode" -- "$hg" segment --images "$dir/img" --out "$dir/s"
    echo garbage >"$dir/x.avi"
    expect_error "x\.avi: OpenCV cannot open" -- "$hg" segment --video "$dir/x.avi" --out "$dir/s2"
    expect_error "platform index 5 out of range" -- "$hg" --cl-platform 5 quadtree --backend opencl --frames 1 --width 8 --height 8 ;;
  small_cli)  # defect 13
    expect_error "--frames: .*not in range" -- "$hg" reconstruct --dataset "$good" --frames 0 --out "$dir/r"
    expect_error "--preview-frame: .*not in range" -- "$hg" reconstruct --dataset "$good" --preview-frame -5 --out "$dir/r"
    expect_error "--cl-device: .*not in range" -- "$hg" --cl-device -7 devices
    expect_error "unknown subcommand 'frobnicate'" -- "$hg" frobnicate ;;
  *) fail "no such case" ;;
esac
