#!/usr/bin/env python3
"""Markdown tables of `hullgraph segment --report` files: quality per sequence and method (all
pixels and outside the robot's occlusion mask), and the per-frame times of the same run."""
import json
import os
import sys


def name_of(path, report):
    base = os.path.basename(path)
    return base[len("segment-"):-len(".json")] if base.startswith("segment-") else report.get("input", base)


def main(paths):
    quality, timing = [], []
    for path in paths:
        with open(path) as f:
            r = json.load(f)
        seq = name_of(path, r)
        cams = r["cameras"]
        frames = sum(c["frames"] for c in cams)
        size = f'{len(cams)} cam x {cams[0]["frames"]} frames'
        methods = ["hullgraph"] + r.get("peers", [])
        ms = {"hullgraph": sum(c["node_ms_per_frame"] * c["frames"] for c in cams) / max(frames, 1)}
        for p in r.get("peers", []):
            ms[p] = sum(c[p + "_ms_per_frame"] * c["frames"] for c in cams) / max(frames, 1)
        timing.append((seq, size, ms, methods))
        overall = r.get("overall")
        if not overall:
            continue
        for m in methods:
            a, o = overall[m], overall[m + "_outside_robot"]
            extra = f'{overall["min_frame_recall"]:.3f}' if m == "hullgraph" else ""
            quality.append(f'| {seq} | {m} | {a["precision"]:.3f} | {a["recall"]:.3f} | **{a["f_measure"]:.3f}** | '
                           f'{a["pwc"]:.2f} | {o["f_measure"]:.3f} | {extra} |')
    print("| sequence | method | precision | recall | F | PWC % | F outside robot mask | lowest frame recall |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    print("\n".join(quality))
    print()
    if all(t[3] == timing[0][3] for t in timing):
        print("| sequence | frames | " + " | ".join(timing[0][3]) + " |")
        print("|---|---|" + "---:|" * len(timing[0][3]))
        for seq, size, ms, methods in timing:
            print(f"| {seq} | {size} | " + " | ".join(f"{ms[m]:.2f}" for m in methods) + " |")
    else:  # runs with different peers: name each time
        print("| sequence | frames | hullgraph | peers |")
        print("|---|---|---:|---|")
        for seq, size, ms, methods in timing:
            peers = ", ".join(f"{m} {ms[m]:.2f}" for m in methods[1:])
            print(f"| {seq} | {size} | {ms['hullgraph']:.2f} | {peers} |")
    print("\n(ms per frame and camera, wall time on the host, hullgraph's camera node incl. upload and download)")


if __name__ == "__main__":
    main(sys.argv[1:])
