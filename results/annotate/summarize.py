#!/usr/bin/env python3
"""Summarise bench_annotate JSON outputs (Google Benchmark) into a Markdown table of medians.

Usage: summarize.py bench1.json [bench2.json ...] > table.md
"""
import json
import statistics
import sys
from collections import defaultdict

runs = defaultdict(list)
context = None
for path in sys.argv[1:]:
    d = json.load(open(path))
    context = context or d["context"]
    for b in d["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        runs[b["run_name"]].append(b)

print(f"Machine: {context['num_cpus']} x {context['mhz_per_cpu']} MHz, load average at start "
      f"{', '.join(f'{x:.1f}' for x in context.get('load_avg', []))} (shared machine).\n")
print("| benchmark | runs | wall s (median) | process CPU s (median) | CPU s / 2 cores | pass 1 s | pass 2 s | points / frame | static cells |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for name, bs in runs.items():
    unit = bs[0]["time_unit"]
    scale = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[unit]
    wall = statistics.median(b["real_time"] * scale for b in bs)
    cpu = statistics.median(b.get("process_cpu_s", b["cpu_time"] * scale) for b in bs)
    def med(k):
        v = [b[k] for b in bs if k in b]
        return f"{statistics.median(v):.2f}" if v else ""
    def medi(k):
        v = [b[k] for b in bs if k in b]
        return f"{statistics.median(v):.0f}" if v else ""
    per2 = f"{cpu / 2:.3f}" if "process_cpu_s" in bs[0] else "(1 thread)"
    print(f"| {name} | {len(bs)} | {wall:.3f} | {cpu:.3f} | {per2} | {med('pass1_s')} | {med('pass2_s')} | {medi('points_per_frame')} | {medi('static_cells')} |")
