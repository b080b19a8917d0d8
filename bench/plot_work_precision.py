#!/usr/bin/python3
"""Plots of the integrator study (optional: needs python3-matplotlib).

  plot_work_precision.py work_precision.csv [peer.csv ...] --out DIR [--energy energy_drift.csv]
  plot_work_precision.py --summary work_precision.csv PROBLEM MEASURE TARGET_ERROR BASELINE_METHOD

Work-precision: DIR/wp_PROBLEM.png for each problem, one panel per error
measure, log error against log wall time (the minimum over repetitions),
one curve per method with its own colour, marker and line style; the
peers (Boost.Odeint, REBOUND rows in further CSVs of the same columns)
dashed. Energy drift: |dE/E| against time over the long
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


# Axis labels with units, by error measure (the Solar System in AU).
MEASURE_LABELS = {
    "position_error": "final position error [length]",
    "max_energy_error": "max |ΔE/E| over the run",
    "global_error": "final phase-space error [length]",
    "final_point_error": "final position error [length]",
    "reference_error": "error / amplitude",
}
PROBLEM_UNITS = {"outer_solar_system": "AU"}
PEER_STYLE = {"odeint": "--", "rebound": "--"}
PARTIX_STYLES = ["-", "-.", ":"]
MARKERS = ["o", "s", "^", "v", "D", "P", "X", "*", "<", ">"]


def read_curves(paths):
    curves = defaultdict(lambda: defaultdict(list))
    peers = {}
    order = []
    for path in paths:
        for row in csv.DictReader(open(path)):
            err, wall = float(row["error"]), float(row["wall_min_s"])
            if row["problem"] not in order:
                order.append(row["problem"])
            if not (err > 0 and wall > 0) or err != err or err > 1e3:
                continue  # unstable runs and exact zeros do not go on a log plot
            curves[row["problem"]][(row["measure"], row["method"])].append((wall, err))
            peers[row["method"]] = row["peer"]
    return curves, peers, order


def work_precision(paths, out_dir):
    """One figure per problem, its error measures side by side."""
    need_matplotlib()
    import os
    curves, peers, order = read_curves(paths)
    methods = sorted(peers, key=lambda m: (peers[m] != "partix", m))
    colours = {m: plt.cm.tab20(i % 20) for i, m in enumerate(methods)}
    styles = {}
    for i, m in enumerate(methods):
        styles[m] = PEER_STYLE.get(peers[m], PARTIX_STYLES[i % len(PARTIX_STYLES)])
    written = []
    for problem in order:
        if problem not in curves:
            continue
        measures = list(dict.fromkeys(k[0] for k in curves[problem]))
        fig, axes = plt.subplots(1, len(measures), figsize=(6.4 * len(measures), 4.8), squeeze=False)
        for ax, measure in zip(axes.flat, measures):
            for (ms, m), pts in sorted(curves[problem].items(), key=lambda kv: methods.index(kv[0][1])):
                if ms != measure:
                    continue
                pts.sort()
                label = m if peers[m] == "partix" else f"{m} ({peers[m]})" if not m.startswith(peers[m]) else m
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], styles[m], marker=MARKERS[methods.index(m) % 10],
                          ms=4, lw=1.4, color=colours[m], label=label)
            ylabel = MEASURE_LABELS.get(measure, measure)
            if problem in PROBLEM_UNITS:
                ylabel = ylabel.replace("[length]", f"[{PROBLEM_UNITS[problem]}]")
            ax.set_xlabel("wall time per run [s]", fontsize=12)
            ax.set_ylabel(ylabel, fontsize=12)
            ax.tick_params(labelsize=11)
            ax.grid(True, which="major", lw=0.4)
        axes.flat[0].legend(fontsize=9, ncol=2, loc="best")
        fig.suptitle(f"{problem}: lower is more accurate, left is faster (peers dashed)", fontsize=13)
        fig.tight_layout()
        png = os.path.join(out_dir, f"wp_{problem}.png")
        fig.savefig(png, dpi=72)
        plt.close(fig)
        written.append(png)
    print("\n".join(written))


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
    args = sys.argv[1:]
    if len(args) == 6 and args[0] == "--summary":
        summary(args[1], args[2], args[3], float(args[4]), args[5])
        sys.exit(0)
    if "--out" not in args or args.index("--out") + 1 >= len(args):
        sys.exit(__doc__)
    k = args.index("--out")
    out_dir = args[k + 1]
    rest = args[:k] + args[k + 2:]
    energy = None
    if "--energy" in rest:
        j = rest.index("--energy")
        energy = rest[j + 1]
        rest = rest[:j] + rest[j + 2:]
    if not rest:
        sys.exit(__doc__)
    work_precision(rest, out_dir)
    if energy:
        energy_drift(energy, out_dir + "/energy_drift.png")
