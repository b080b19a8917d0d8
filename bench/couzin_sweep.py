#!/usr/bin/env python3
"""The collective states of Couzin et al. (2002) as the zone of orientation
widens: scenes/mill.toml (N = 100, zone of attraction 12 wide) with
delta r_o = orientation_radius - repulsion_radius from 0 to 13, several
seeds each; the mean polarisation and milling over the second half of each
run (300 s, 3000 steps), with the state each mean says.

    PYTHONPATH=build/python python3 bench/couzin_sweep.py [--seeds 4] [--plot bench/plots/couzin_phases.png]

PARTIX_BENCH_TINY=1 runs two widths, one seed, 300 steps (the smoke run).
"""

import argparse
import os
import pathlib

import numpy as np

import partix

SCENE = pathlib.Path(__file__).resolve().parents[1] / "scenes" / "mill.toml"
TINY = os.environ.get("PARTIX_BENCH_TINY") == "1"


def state(p, m):
    # The paper's four: milling with little polarisation is the torus; the
    # polarised groups are dynamic (turning, polarisation ~0.85) or highly
    # parallel (> 0.95); neither is the swarm.
    if m > 0.5 and p < 0.3:
        return "torus"
    if p > 0.95:
        return "highly parallel"
    if p > 0.5:
        return "dynamic parallel"
    return "swarm"


def run(delta_o, seed, steps):
    # The zone of attraction stays 12 wide beyond the zone of orientation.
    sim = partix.Simulation(SCENE, set=[f"forces.0.orientation_radius={1.0 + delta_o}",
                                        f"forces.0.radius={1.0 + delta_o + 12.0}", f"simulation.seed={seed}",
                                        f"simulation.steps={steps}"])
    pol, mill = [], []
    for k in range(steps // 10):
        sim.step(10)
        if 10 * (k + 1) > steps // 2:
            d = sim.diagnostics()
            pol.append(d["polarisation"])
            mill.append(d["milling"])
    return np.mean(pol), np.mean(mill)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--plot", default="")
    args = ap.parse_args()
    widths = [0, 0.5, 1, 1.5, 2, 2.5, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]
    seeds, steps = range(1, args.seeds + 1), 3000
    if TINY:
        widths, seeds, steps = [1, 13], [1], 300
    print(f"{'delta_r_o':>9s} {'polarisation':>13s} {'milling':>8s}  states (one per seed)")
    rows = []
    for w in widths:
        runs = [run(w, s, steps) for s in seeds]
        p = np.mean([r[0] for r in runs])
        m = np.mean([r[1] for r in runs])
        rows.append((w, p, m, [r[0] for r in runs], [r[1] for r in runs]))
        print(f"{w:9.1f} {p:13.3f} {m:8.3f}  " + ", ".join(state(*r) for r in runs))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        for w, _, _, ps, ms in rows:
            ax.plot([w] * len(ps), ps, "o", color="tab:blue", alpha=0.5)
            ax.plot([w] * len(ms), ms, "s", color="tab:orange", alpha=0.5)
        ax.plot([r[0] for r in rows], [r[1] for r in rows], "-", color="tab:blue", label="polarisation")
        ax.plot([r[0] for r in rows], [r[2] for r in rows], "-", color="tab:orange", label="milling")
        ax.set_xlabel("width of the zone of orientation, delta r_o")
        ax.set_ylabel("order parameter (second half of the run)")
        ax.set_title("Couzin et al. (2002) zones, N = 100, delta r_a = 12")
        ax.set_ylim(0, 1.02)
        ax.legend(loc="center right")
        fig.tight_layout()
        fig.savefig(args.plot, dpi=100)
        print("wrote", args.plot)


if __name__ == "__main__":
    main()
