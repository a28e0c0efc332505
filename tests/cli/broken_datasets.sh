#!/usr/bin/env bash
# broken_datasets.sh HULLGRAPH DATASET WORKDIR: copies a valid dataset, breaks one thing per
# copy, and checks that `hullgraph dataset` rejects each with exit code 2 and one line naming
# the problem.
set -u
hg=$1 good=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fails=0
check() {  # name, regex, then the commands that break the copy (run inside it)
  local name=$1 regex=$2
  shift 2
  local dir="$work/$name"
  cp -r "$good" "$dir"
  (cd "$dir" && eval "$@")
  local out rc
  out=$("$hg" dataset "$dir" 2>&1)
  rc=$?
  if [[ $rc -ne 2 ]] || ! grep -Eq -- "$regex" <<<"$out" || [[ $(wc -l <<<"$out") -ne 1 ]]; then
    echo "FAIL $name: exit $rc, output: $out"
    fails=$((fails + 1))
  else
    echo "ok   $name: $out"
  fi
}
check missing_camera 'cam_01\.yml' 'rm cameras/cam_01.yml'
check broken_camera 'cam_00\.yml' 'echo "camera_matrix: [1, 2" > cameras/cam_00.yml'
check size_mismatch 'cam_02.*size|size.*cam_02' 'sed -i "s/^image_width: .*/image_width: 999/" cameras/cam_02.yml'
check frame_count 'cam_01' 'rm frames/cam_01/000002.png'
check frame_gap '000001\.png' 'rm frames/cam_03/000001.png frames/cam_04/000001.png; for c in frames/cam_*; do rm -f $c/000001.png; done'
check joints_rows 'joints\.csv' 'head -n 2 robot/joints.csv > j && mv j robot/joints.csv'
check joints_value 'joints\.csv' 'sed -i "3s/,[^,]*$/,abc/" robot/joints.csv'
check missing_scene 'scene\.json' 'rm scene.json'
check bad_scene 'scene\.json' 'echo "{ nope" > scene.json'
check missing_gt 'gt' 'rm -r gt/cam_05'
check bad_scene_content 'scene\.json.*robot' 'python3 -c "import json;d=json.load(open(\"scene.json\"));del d[\"robot\"];json.dump(d,open(\"scene.json\",\"w\"))"'
check not_a_dataset 'frames|cameras' 'rm -r cameras frames'
exit $((fails > 0))
