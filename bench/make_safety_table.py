#!/usr/bin/env python3
"""The markdown table of bench/safety_sweep.sh from hullgraph reconstruct reports."""
import json
import os
import sys

print("| scene | k | abstention | frames with FN | max FN (litres) | FN litre-frames | excess m³ (occupied + unknown) "
      "| IoU | abstained pixels | server ms |")
print("|---|---|---|---|---|---|---|---|---|---|")
for path in sys.argv[1:]:
    r = json.load(open(path))
    a = r["accuracy"]
    ab = r.get("abstention", {})
    if ab.get("enabled"):
        rules = [f"p≥{ab['probability']:.3f}"]
        if ab.get("dark_level", 0) > 0:
            rules.append(f"dark<{ab['dark_level']}")
        if ab.get("clip_level", 256) < 256:
            rules.append(f"clip≥{ab['clip_level']}")
        if ab.get("distance", 0) > 0:
            rules.append(f"dist>{ab['distance']:g}")
        rules = ", ".join(rules)
    else:
        rules = "none"
    fn_sum = sum(f.get("false_negative_m3", 0) for f in r["per_frame"]) * 1e3
    scene = os.path.basename(path).split("-k")[0]
    k = f"{r.get('free_votes', 1)}{' + majority' if r.get('free_majority') else ''}"
    print(f"| {scene} | {k} | {rules} | {a['frames_with_false_negative']} of {a['scored_frames']} "
          f"| {a['max_false_negative_m3'] * 1e3:.2f} | {fn_sum:.1f} "
          f"| {a['mean_excess_m3']:.3f} ({a['mean_occupied_excess_m3']:.3f} + {a['mean_unknown_excess_m3']:.3f}) "
          f"| {a['mean_iou']:.3f} | {100 * a['mean_abstained_share']:.1f} % | {r['mean_ms']['server']:.0f} |")
