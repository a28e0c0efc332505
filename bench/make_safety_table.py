#!/usr/bin/env python3
"""The markdown table of bench/safety_sweep.sh from hullgraph reconstruct reports."""
import json
import os
import sys

print("| scene | silhouettes | k | abstention | frames with FN | max FN (litres) | FN litre-frames "
      "| excess m³ (occupied + unknown) | IoU | abstained pixels | F | lowest recall | server ms |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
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
    scene = r.get("scene") or os.path.basename(path).split("-")[0]
    sil = r.get("silhouettes", "segment")
    bm = r.get("background_model", {})
    if sil == "segment" and (bm.get("patterns", 3) != 3 or bm.get("blend_weight", 0) > 0 or bm.get("weight_gate_own")):
        sil = f"segment K{bm['patterns']}" + (f" blend {bm['blend_weight']:g}" if bm.get("blend_weight", 0) > 0 else "") + \
            (" gate" if bm.get("weight_gate_own") else "")
    seg = r.get("segmentation")
    f_measure = f"{seg['scores']['f_measure']:.3f}" if seg else "-"
    lowest = f"{seg['min_frame_recall']:.3f}" if seg else "-"
    k = f"{r.get('free_votes', 1)}{' + majority' if r.get('free_majority') else ''}"
    print(f"| {scene} | {sil} | {k} | {rules} | {a['frames_with_false_negative']} of {a['scored_frames']} "
          f"| {a['max_false_negative_m3'] * 1e3:.2f} | {fn_sum:.1f} "
          f"| {a['mean_excess_m3']:.3f} ({a['mean_occupied_excess_m3']:.3f} + {a['mean_unknown_excess_m3']:.3f}) "
          f"| {a['mean_iou']:.3f} | {100 * a['mean_abstained_share']:.1f} % | {f_measure} | {lowest} "
          f"| {r['mean_ms']['server']:.0f} |")
