#!/usr/bin/env python3
"""What a step costs from Python: sim.step(1) called in a Python loop against
sim.step(K), whose K steps run in one C++ loop (System::step, as a C++ host
calls it), for N = 1 (the Kepler orbit) and N = 1e5 (bodies in a uniform
field, the cheapest kernel: overhead at its most visible), and a Barnes-Hut
Plummer sphere of 1e5 for scale.

    PYTHONPATH=build/python python3 bench/python_step.py [--repeats 5]

PARTIX_BENCH_TINY=1 runs each case once at a tiny size (the test suite's
smoke run). Prints one row per case: ns per step each way and the ratio.
"""

import argparse
import os
import time

import numpy as np

import partix

TINY = os.environ.get("PARTIX_BENCH_TINY") == "1"


def kepler():
    return partix.Simulation({"simulation": {"dt": 1e-3, "integrator": "leapfrog"},
                              "forces": [{"type": "central", "gm": 1.0}],
                              "generators": [{"type": "orbit", "semi_major_axis": 1.0, "eccentricity": 0.5}]},
                             threads=1)


def falling(n):
    def make():
        sim = partix.Simulation({"simulation": {"dt": 1e-3, "integrator": "leapfrog"},
                                 "forces": [{"type": "uniform", "g": [0.0, 0.0, -9.81]}]})
        sim.add_particles(np.random.default_rng(1).uniform(-1.0, 1.0, size=(n, 3)))
        return sim
    return make


def plummer(n):
    return lambda: partix.Simulation({"simulation": {"dt": 1e-3, "integrator": "leapfrog"},
                                      "forces": [{"type": "gravity", "solver": "barnes-hut", "softening": 0.01}],
                                      "generators": [{"type": "plummer", "count": n}]})


def per_step(sim, steps, one_by_one):
    start = time.perf_counter()
    if one_by_one:
        for _ in range(steps):
            sim.step(1)
    else:
        sim.step(steps)
    return (time.perf_counter() - start) / steps


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()
    cases = [("kepler N=1", kepler, 200000), ("uniform field N=1e5", falling(100000), 400),
             ("Barnes-Hut Plummer N=1e5", plummer(100000), 5)]
    if TINY:
        cases = [("kepler N=1", kepler, 100), ("uniform field N=1e3", falling(1000), 20),
                 ("Barnes-Hut Plummer N=1e3", plummer(1000), 2)]
        args.repeats = 1
    print(f"{'case':28s} {'step(1) loop ns':>16s} {'step(K) ns':>12s} {'ratio':>7s}")
    for name, make, steps in cases:
        sim = make()
        sim.step(max(1, steps // 10))  # warm: trees, caches, threads
        # Interleaved, the best of each: a shared machine's load hits both.
        loop, inner = [], []
        for _ in range(args.repeats):
            loop.append(per_step(sim, steps, True))
            inner.append(per_step(sim, steps, False))
        a, b = min(loop), min(inner)
        print(f"{name:28s} {a * 1e9:16.0f} {b * 1e9:12.0f} {a / b:7.2f}")


if __name__ == "__main__":
    main()
