#!/usr/bin/env python3
"""Runs scenes/dam_break.toml with CSV snapshots, measures the surge front
(the third farthest particle, so that a droplet ahead does not count) and
plots Z = x / a against T = t sqrt(2 g / a) beside the experiment of
Martin & Moyce (1952), with a frame sequence of the collapse rendered by
matplotlib from the same snapshots.

usage: python3 bench/plot_dam_break.py build/bin/partix -o bench/plots
(Debian: python3-matplotlib, python3-numpy)
"""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

# Martin & Moyce, n^2 = 2 (height 2a): their Figure 3, a = 2.25 in, and the
# same experiment as Koshizuka & Oka (1996) replot it.
MM_225 = [(0.832, 1.217), (1.219, 1.474), (1.997, 2.292), (2.547, 2.995), (3.345, 4.134)]
MM_KO = [(0.381, 1.111), (0.769, 1.252), (1.153, 1.505), (1.537, 1.892), (1.935, 2.241), (2.323, 2.615),
         (2.719, 3.003), (3.096, 3.624)]
A, G, DT = 0.1, 9.81, 5e-4


def read(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    d = np.loadtxt(path, delimiter=",", skiprows=1)
    return d[:, names.index("x")], d[:, names.index("z")], np.hypot(d[:, names.index("vx")], d[:, names.index("vz")])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("partix", help="the partix program")
    ap.add_argument("-o", "--output", required=True, help="folder for dam_break_front.png, dam_break_frames.png and the CSV")
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scene = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "dam_break.toml")
    with tempfile.TemporaryDirectory() as out:
        r = subprocess.run([args.partix, "run", scene, "--out", out, "--quiet", "--set", "output.snapshot_every=10",
                            "--set", "output.format=\"csv\""], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit("error: partix run failed (%d): %s" % (r.returncode, r.stderr.strip()))
        files = sorted(glob.glob(os.path.join(out, "snapshot_*.csv")))
        steps = [int(re.search(r"_(\d+)\.csv$", f).group(1)) for f in files]
        T, Z, frames = [], [], {}
        for s, f in zip(steps, files):
            x, z, speed = read(f)
            T.append(s * DT * np.sqrt(2 * G / A))
            Z.append(np.sort(x)[-3] / A)
            if s in (0, 100, 200, 300, 400):
                frames[s] = (x, z, speed)
    os.makedirs(args.output, exist_ok=True)
    np.savetxt(os.path.join(args.output, "dam_break_front.csv"), np.column_stack([T, Z]), delimiter=",",
               header="T,Z", comments="", fmt="%.6g")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(T, Z, "-", color="C0", label="partix PBF (12,500 particles, 4 iterations)")
    ax.plot(*zip(*MM_225), "s", mfc="none", color="k", label="Martin & Moyce 1952, a = 2.25 in")
    ax.plot(*zip(*MM_KO), "o", mfc="none", color="C3", label="Martin & Moyce, as Koshizuka & Oka 1996 plot it")
    ax.axvspan(0.5, 2.5, color="0.92", zorder=0, label="the test's range (within 15%)")
    ax.set_xlabel(r"$T = t\,\sqrt{2g/a}$")
    ax.set_ylabel(r"$Z = x_{front}/a$")
    ax.set_xlim(0, 3.3)
    ax.set_ylim(0.8, 4.2)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, "dam_break_front.png"), dpi=110)
    fig, axes = plt.subplots(len(frames), 1, figsize=(6, 1.35 * len(frames)), sharex=True)
    for ax, (s, (x, z, speed)) in zip(axes, sorted(frames.items())):
        ax.scatter(x, z, c=speed, s=1.5, cmap="viridis", vmin=0, vmax=2.5, linewidths=0)
        ax.set_aspect("equal")
        ax.set_xlim(0, 0.5)
        ax.set_ylim(0, 0.21)
        ax.set_yticks([0, 0.1, 0.2])
        ax.text(0.49, 0.18, "T = %.2f" % (s * DT * np.sqrt(2 * G / A)), ha="right", fontsize=8)
    axes[-1].set_xlabel("x (m), colour: speed 0 to 2.5 m/s")
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, "dam_break_frames.png"), dpi=110)
    print("front at T = 1, 2: Z = %.3f, %.3f" % (np.interp(1.0, T, Z), np.interp(2.0, T, Z)))


if __name__ == "__main__":
    main()
