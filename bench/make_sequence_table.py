#!/usr/bin/env python3
"""The whole-sequence table of bench/README.md from `hullgraph reconstruct --report` files.

Usage: make_sequence_table.py [LABEL=]REPORT.json ...
One row per report, after start-up: the server's time (robot masks and octree levels) and the
octree levels' time per frame (p50 / p95 / max, ms), the nodes checked per frame (p50 / p95 /
max), where the work went (per frame: nodes new from a split, splits for a mixed vote, splits
not made because nothing could be freed, votes settled early), and the accuracy (the largest
false-negative volume of a frame, mean IoU, mean excess). LABEL defaults to the report's name.
"""
import json
import os
import sys


def dist(d):
    return f"{d['p50']:.0f} / {d['p95']:.0f} / {d['max']:.0f}"


def nodes(d):
    return f"{d['p50'] / 1e6:.2f} / {d['p95'] / 1e6:.2f} / {d['max'] / 1e6:.2f}"


def thousands(v):
    return f"{v / 1e3:.0f}k"


def main(args):
    if not args:
        print(__doc__, file=sys.stderr)
        return 2
    print("| run | silhouettes | frames | server ms p50 / p95 / max | octree levels ms p50 / p95 / max "
          "| nodes checked M p50 / p95 / max | new | splits (mixed) | not split | settled early "
          "| max FN (L) | IoU | excess m³ |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for arg in args:
        label, path = arg.split("=", 1) if "=" in arg else (os.path.splitext(os.path.basename(arg))[0], arg)
        try:
            with open(path) as f:
                r = json.load(f)
        except (OSError, ValueError) as e:
            print(f"make_sequence_table: {path}: {e}", file=sys.stderr)
            return 2
        a = r["after_startup"]
        w = a.get("work_per_frame", {})
        acc = r.get("accuracy", {})
        cell = lambda k: thousands(w[k]) if k in w else "–"
        print(f"| {label} | {r.get('silhouettes', '?')} | {a['server_ms']['frames']} | {dist(a['server_ms'])} "
              f"| {dist(a['octree_levels_ms'])} | {nodes(a['nodes_checked'])} | {cell('new')} | {cell('split_mixed')} "
              f"| {cell('pruned')} | {cell('early')} | {1e3 * acc.get('max_false_negative_m3', 0):.2f} "
              f"| {acc.get('mean_iou', 0):.3f} | {acc.get('mean_excess_m3', 0):.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
