#!/usr/bin/env bash
# The closed loop's comparison table (issue 18): the blackboard against each of its agents alone
# and the two baselines, on the default cell, then the blackboard on the two bench scenes; one
# JSON report per run in build/reports/run-table/, and the table as Markdown on stdout.
# Usage: bench/run_table.sh [extra `hullgraph run` options, e.g. --frames 90]
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh build >/dev/null
out=build/reports/run-table
mkdir -p "$out"
run() {  # name, then options
  local name=$1
  shift
  ./build/host/hullgraph run --width 480 --height 270 --quiet "$@" --report "$out/$name.json" "${EXTRA[@]}" >"$out/$name.txt"
}
EXTRA=("$@")
run blackboard
run prm --planners prm
run rrt --planners rrt
run spline --planners spline
run ssm --baseline ssm
run moveit --baseline moveit
run reach-blackboard --scene bench/scenes/run_reach.json
run reach-ssm --scene bench/scenes/run_reach.json --baseline ssm
run two-workers-blackboard --scene bench/scenes/run_two_workers.json
python3 - "$out" <<'PY'
import json, sys, os
out = sys.argv[1]
names = ["blackboard", "prm", "rrt", "spline", "ssm", "moveit", "reach-blackboard", "reach-ssm", "two-workers-blackboard"]
print("| run | goals | contacts moving / stopped | S_p undercut (periods) | min true separation moving (m) | mean joint speed | moving | valid path latency median / p99 (ms) | frames without a valid path |")
print("|---|---|---|---|---|---|---|---|---|")
for n in names:
    p = os.path.join(out, n + ".json")
    if not os.path.exists(p):
        continue
    r = json.load(open(p))
    lat = r["path_latency_ms"]
    med = f'{lat["median"]:.0f} / {lat["p99"]:.0f}' if lat.get("count") else "-"
    sep = r["min_separation_moving"]
    print(f'| {n} | {r["goals_reached"]} | {r["contacts_moving"]} / {r["contacts_stopped"]} | {r["protective_violations"]} of {r["control_steps"]} | '
          f'{"-" if sep < 0 else f"{sep:.3f}"} | {r["mean_joint_speed"]:.3f} | {100 * r["moving_fraction"]:.0f} % | {med} | {r["frames_without_path"]} of {r["frames"]} |')
PY
