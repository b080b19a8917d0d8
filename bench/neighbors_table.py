#!/usr/bin/env python3
"""Markdown table of bench_neighbors JSON output: neighbours per second of
each method, and its ratio to nanoflann with queries in cell order measured
in the same run (same points, N, k and threads).

  build/bin/bench_neighbors --benchmark_format=json > neighbors.json
  python3 bench/neighbors_table.py neighbors.json
"""
import json
import sys

rows = {}
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    parts = b["name"].split("/")
    method, dist = parts[0], parts[1]
    args = dict(p.split(":") for p in parts[2:] if ":" in p and p.split(":")[0] in ("N", "k", "threads"))
    key = (dist, int(args["N"]), int(args["k"]), int(args["threads"]))
    rows.setdefault(key, {})[method] = (b["neighbors_per_second"], b["bytes_per_particle"], b["mean_neighbors"])

methods = ["grid", "grid_cell_order", "kdtree", "kdtree_cell_order", "nanoflann_input_order", "nanoflann_cell_order"]
print("| points | N | k | threads | found/particle | " + " | ".join(methods) + " |")
print("|---|---|---|---|---|" + "---|" * len(methods))
for key in sorted(rows):
    r = rows[key]
    base = r.get("nanoflann_cell_order", (None,))[0]
    cells = []
    for m in methods:
        if m not in r:
            cells.append("")
            continue
        rate = r[m][0] / 1e6
        cells.append(f"{rate:.1f} M/s ({r[m][0] / base:.2f}x)" if base else f"{rate:.1f} M/s")
    mean = next(iter(r.values()))[2]
    print(f"| {key[0]} | {key[1]:.0e} | {key[2]} | {key[3]} | {mean:.1f} | " + " | ".join(cells) + " |")
print()
print("bytes per particle: " + ", ".join(
    f"{m} {next(r[m][1] for r in rows.values() if m in r):.1f}" for m in methods if any(m in r for r in rows.values())))
