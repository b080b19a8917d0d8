#!/usr/bin/env python3
"""A Plummer sphere set up in NumPy, stepped by partix, plotted with matplotlib.

    PYTHONPATH=build/python python3 examples/python/plummer.py [--n 10000] [--steps 100] [--out .]

Samples the sphere (Aarseth, Henon & Wielen 1974) in N-body units (G = M = 1,
virial radius 1, E = -1/4), adds it to a Barnes-Hut scene built from a dict,
takes 100 leapfrog steps and writes plummer.png: the relative energy error
against time, and the projected density.
"""

import argparse
import os

import numpy as np

import partix


def plummer_sphere(n, rng):
    a = 3.0 * np.pi / 16.0  # scale radius of virial radius 1
    # Radii from the cumulative mass m(<r) = r^3 / (r^2 + a^2)^(3/2),
    # inverted; the outer 1e-3 of the mass is left out (radii beyond ~20 a).
    m = rng.uniform(0.0, 0.999, n)
    r = a / np.sqrt(m ** (-2.0 / 3.0) - 1.0)
    x = r[:, None] * isotropic(n, rng)
    # Speeds by von Neumann rejection from g(q) = q^2 (1 - q^2)^(7/2), q = v / v_esc.
    q = np.empty(0)
    while q.size < n:
        trial = rng.uniform(0.0, 1.0, 2 * n)
        keep = rng.uniform(0.0, 0.1, 2 * n) < trial**2 * (1.0 - trial**2) ** 3.5
        q = np.concatenate([q, trial[keep]])
    v_esc = np.sqrt(2.0) * (r * r + a * a) ** -0.25
    v = (q[:n] * v_esc)[:, None] * isotropic(n, rng)
    # To the centre-of-mass frame.
    return x - x.mean(axis=0), v - v.mean(axis=0)


def isotropic(n, rng):
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=1)[:, None]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=10000)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--out", default=".")
    p.add_argument("--threads", type=int, default=0)
    args = p.parse_args()

    rng = np.random.default_rng(42)
    x, v = plummer_sphere(args.n, rng)
    sim = partix.Simulation(
        {
            "name": "plummer from numpy",
            "simulation": {"dt": 0.01, "integrator": "leapfrog"},
            "particles": {"mass": 1.0 / args.n},
            "forces": [{"type": "gravity", "solver": "barnes-hut", "theta": 0.5, "softening": 0.01}],
        },
        threads=args.threads,
    )
    sim.add_particles(x, v)

    t, energy = [sim.time], [sim.diagnostics()["energy"]]
    for _ in range(args.steps):
        sim.step()
        t.append(sim.time)
        energy.append(sim.diagnostics()["energy"])
    error = np.abs(np.array(energy) / energy[0] - 1.0)
    print(f"N = {sim.n}, {sim.step_index} steps to t = {sim.time:g}: E0 = {energy[0]:.6f}, "
          f"max |dE/E| = {error.max():.3e}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_e, ax_d) = plt.subplots(1, 2, figsize=(11, 4.5))
    ax_e.semilogy(t[1:], error[1:])
    ax_e.set_xlabel("time (N-body units)")
    ax_e.set_ylabel("|E - E0| / |E0|")
    ax_e.set_title(f"energy error, leapfrog dt = {sim.dt:g}")
    pos = sim.positions
    counts, xe, ye = np.histogram2d(pos[:, 0], pos[:, 1], bins=200, range=[[-3, 3], [-3, 3]])
    ax_d.imshow(np.log10(counts.T + 1.0), origin="lower", extent=[xe[0], xe[-1], ye[0], ye[-1]], cmap="magma")
    ax_d.set_xlabel("x")
    ax_d.set_ylabel("y")
    ax_d.set_title(f"projected density (log10 count), t = {sim.time:g}")
    fig.tight_layout()
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "plummer.png")
    fig.savefig(path, dpi=100)
    print("wrote", path)


if __name__ == "__main__":
    main()
