#!/usr/bin/env python3
"""The medians of criterion's last measurements (target/criterion/**/new/estimates.json) as a
Markdown table, one row per benchmark id, in the order they were measured.

Usage: benches/summary.py [--since EPOCH_SECONDS] [--dir target/criterion]
"""
import argparse
import json
import os


def show(ns):
    if ns < 1e3:
        return f"{ns:.1f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.2f} µs"
    if ns < 1e9:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e9:.2f} s"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--since", type=float, default=0.0)
    ap.add_argument("--dir", default=os.path.join("target", "criterion"))
    a = ap.parse_args()
    rows = []
    for root, _dirs, files in os.walk(a.dir):
        if os.path.basename(root) != "new" or "estimates.json" not in files:
            continue
        est = os.path.join(root, "estimates.json")
        mtime = os.path.getmtime(est)
        if mtime < a.since:
            continue
        with open(os.path.join(root, "benchmark.json")) as f:
            bench = json.load(f)
        with open(est) as f:
            e = json.load(f)["median"]
        lo, hi = e["confidence_interval"]["lower_bound"], e["confidence_interval"]["upper_bound"]
        rows.append((mtime, bench["full_id"], e["point_estimate"], lo, hi))
    rows.sort()
    print("| benchmark | median | 95 % CI |")
    print("|---|---|---|")
    for _, name, med, lo, hi in rows:
        print(f"| {name} | {show(med)} | {show(lo)} – {show(hi)} |")


if __name__ == "__main__":
    main()
