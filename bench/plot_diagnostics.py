#!/usr/bin/env python3
"""Plots a run's diagnostics.csv: the relative energy error, momenta and
angular momenta, and every extra column a kernel adds (a flock's
polarisation, granular pressures, ...) against time, one panel each.

usage: python3 bench/plot_diagnostics.py out/galaxy/diagnostics.csv -o energy.png
(Debian: python3-matplotlib, python3-numpy)
"""
import argparse
import sys

import numpy as np

BASE = ["step", "time", "n", "kinetic", "potential", "energy", "px", "py", "pz", "lx", "ly", "lz"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv", help="a run's diagnostics.csv")
    ap.add_argument("-o", "--output", required=True, help="PNG to write")
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:
        d = np.genfromtxt(args.csv, delimiter=",", names=True)
    except (OSError, ValueError) as e:
        sys.exit("error: %s: not a partix diagnostics file (%s)" % (args.csv, str(e).strip().splitlines()[0]))
    names = d.dtype.names or ()
    missing = [c for c in ("time", "energy", "px", "lx") if c not in names]
    if missing or d.size < 1:
        sys.exit("error: %s: not a partix diagnostics file (missing %s)" % (args.csv, ", ".join(missing) or "rows"))
    d = np.atleast_1d(d)
    t = d["time"]
    panels = []
    e0 = d["energy"][0]
    if e0 != 0:
        panels.append(("relative energy error", [("|E - E0| / |E0|", np.abs(d["energy"] - e0) / abs(e0))], True))
    else:
        panels.append(("energy", [("E", d["energy"])], False))
    panels.append(("momentum", [(c, d[c]) for c in ("px", "py", "pz")], False))
    panels.append(("angular momentum", [(c, d[c]) for c in ("lx", "ly", "lz")], False))
    for c in names:
        if c not in BASE:
            panels.append((c, [(c, d[c])], False))
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.2 * len(panels)), sharex=True, squeeze=False)
    for ax, (title, series, log) in zip(axes[:, 0], panels):
        for label, y in series:
            ax.plot(t, y, label=label, lw=1)
        if log and np.any(series[0][1] > 0):
            ax.set_yscale("log")
        ax.set_ylabel(title)
        if len(series) > 1:
            ax.legend(loc="best", fontsize="small")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time")
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    print("%s: %d panels, %d rows" % (args.output, len(panels), d.size))


if __name__ == "__main__":
    main()
