#!/usr/bin/python3
"""Plots of the integrator study (optional: needs python3-matplotlib).

  plot_work_precision.py work_precision.csv work_precision.png [energy_drift.csv energy_drift.png]
  plot_work_precision.py --summary work_precision.csv PROBLEM MEASURE TARGET_ERROR BASELINE_METHOD

Work-precision: one panel per (problem, error measure), log error against
log wall time (the minimum over repetitions), one curve per method; the
Boost.Odeint peer dashed. Energy drift: |dE/E| against time over the long
Kepler run, with Brouwer's eps*sqrt(steps) reference line.
"""
import csv
import sys
from collections import defaultdict

import math

plt = None


def need_matplotlib():
    global plt
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as pyplot
    except ImportError:  # the plot is optional; the CSV is the result
        sys.exit("matplotlib not found (Debian: apt-get install python3-matplotlib); CSV left as is")
    plt = pyplot


def cost_at(points, target):
    """Wall time at which a method reaches `target` error: log-log
    interpolation between the two sweep points that bracket it (None when
    the sweep never gets there)."""
    pts = sorted(points, key=lambda p: -p[1])  # falling error
    for (w0, e0), (w1, e1) in zip(pts, pts[1:]):
        if e0 >= target >= e1 and e0 > e1:
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(w0) + f * (math.log(w1) - math.log(w0)))
    return None


def summary(path, problem, measure, target, baseline):
    """Markdown table: wall time to reach `target`, as a ratio to `baseline`."""
    curves = defaultdict(list)
    for row in csv.DictReader(open(path)):
        if row["problem"] == problem and row["measure"] == measure:
            curves[row["method"]].append((float(row["wall_min_s"]), float(row["error"])))
    base = cost_at(curves[baseline], target)
    print(f"| method | wall time to {measure} = {target:g} | ratio to {baseline} |")
    print("|---|---|---|")
    for m in sorted(curves, key=lambda m: cost_at(curves[m], target) or math.inf):
        c = cost_at(curves[m], target)
        if c is None:
            print(f"| {m} | not reached | |")
        else:
            print(f"| {m} | {c * 1e3:.3g} ms | {c / base:.2f} |" if base else f"| {m} | {c * 1e3:.3g} ms | |")


def work_precision(path, png):
    need_matplotlib()
    curves = defaultdict(lambda: defaultdict(list))
    peers = {}
    for row in csv.DictReader(open(path)):
        err, wall = float(row["error"]), float(row["wall_min_s"])
        if not (err > 0 and wall > 0) or err != err or err > 1e3:
            continue  # unstable runs and exact zeros do not go on a log plot
        curves[(row["problem"], row["measure"])][row["method"]].append((wall, err))
        peers[row["method"]] = row["peer"]
    panels = sorted(curves, key=lambda k: (list(dict.fromkeys(p for p, _ in curves)).index(k[0]), k[1]))
    cols = 3
    rows = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.6 * rows), squeeze=False)
    methods = sorted(peers)
    colours = {m: plt.cm.tab20(i % 20) for i, m in enumerate(methods)}
    for ax, key in zip(axes.flat, panels):
        for m, pts in sorted(curves[key].items()):
            pts.sort()
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "--" if peers[m] == "odeint" else "-",
                      marker=".", ms=3, lw=1, color=colours[m], label=m)
        ax.set_title(f"{key[0]}: {key[1]}", fontsize=9)
        ax.set_xlabel("wall time [s]", fontsize=8)
        ax.set_ylabel("error", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="major", lw=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    handles = {}
    for ax in axes.flat:
        for h, l in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(l, h)
    fig.legend(handles.values(), handles.keys(), loc="lower right", fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(png, dpi=58)


def energy_drift(path, png):
    need_matplotlib()
    series = defaultdict(list)
    ref = []
    for row in csv.DictReader(open(path)):
        series[f'{row["method"]} ({row["steps_per_orbit"]} steps/orbit)'].append(
            (float(row["orbits"]), float(row["rel_energy_error"])))
        if row["method"] == "yoshida4":
            ref.append((float(row["orbits"]), float(row["brouwer_reference"])))
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for m, pts in series.items():
        ax.loglog([p[0] for p in pts], [max(p[1], 1e-17) for p in pts], lw=1, label=m)
    ax.loglog([p[0] for p in ref], [p[1] for p in ref], "k:", label="eps sqrt(steps of yoshida4) (Brouwer)")
    ax.set_xlabel("time [orbits]")
    ax.set_ylabel("|dE/E| at whole orbits")
    ax.legend(fontsize=8)
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=80)


if __name__ == "__main__":
    if len(sys.argv) == 7 and sys.argv[1] == "--summary":
        summary(sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]), sys.argv[6])
        sys.exit(0)
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    work_precision(sys.argv[1], sys.argv[2])
    if len(sys.argv) >= 5:
        energy_drift(sys.argv[3], sys.argv[4])
