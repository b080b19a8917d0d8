#!/usr/bin/env python3
"""Strong and weak scaling of the distributed engine on this machine, and
the communication model of the README (Distributed runs).

    python3 bench/mpi_scaling.py [BUILD] [--out bench/data/mpi_scaling.csv]

Runs bench_mpi (galaxy scene, leapfrog, Barnes-Hut) under mpirun with
--bind-to none: strong scaling at N = 1e5 on P = 1, 2, 4 ranks of one
thread each (and P = 1 with 2 threads, the one-process baseline on 2
cores), weak scaling at 25,000 and 100,000 particles a rank on P = 1, 2, 4.
On 2 cores P = 4 is oversubscribed: its wall time shows contention, not
scaling; the force time per rank and the bytes sent are what carry over to
a cluster. The model fits max_rank_bytes = c (N/P)^a over the weak runs
with P > 1, and prints the communication time per step it implies for a
cluster network of stated latency and bandwidth.
"""
import csv
import math
import os
import subprocess
import sys

build = sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("--") else "build"
out = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else "bench/data/mpi_scaling.csv"
exe = os.path.join(build, "bin", "bench_mpi")
env = dict(os.environ, OMPI_MCA_mpi_yield_when_idle="1", OMPI_MCA_btl_vader_single_copy_mechanism="none")
tiny = "PARTIX_BENCH_TINY" in os.environ
header = ("scene,scaling,ranks,threads,N,steps,wall_s,max_force_s,mean_force_s,max_comm_s,migrate_s,bytes,"
          "max_rank_bytes,work_balance")
os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
with open(out, "w") as f:
    f.write(header + "\n")


def bench(p, n, threads, weak=False, steps=4):
    cmd = ["mpirun", "-np", str(p), "--oversubscribe", "--allow-run-as-root", "--bind-to", "none", exe, "galaxy",
           str(n), str(steps), "--threads", str(threads), "--csv", out] + (["--weak"] if weak else [])
    subprocess.run(cmd, env=env, check=True, capture_output=True, text=True, timeout=1800)


strong_n = 2000 if tiny else 100000
bench(1, strong_n, 2)
for p in (1, 2, 4):
    bench(p, strong_n, 1)
for per in ((1000,) if tiny else (25000, 100000)):
    for p in (1, 2, 4):
        bench(p, per, 1, weak=True)

rows = list(csv.DictReader(open(out)))
print("%-6s %5s %7s %9s %9s %11s %11s %11s %12s %8s" % ("mode", "ranks", "threads", "N", "wall_s", "max_force_s",
                                                          "mean_force_s", "max_comm_s", "MB/step/rank", "balance"))
for r in rows:
    print("%-6s %5s %7s %9s %9.4f %11.4f %11.4f %11.4f %12.3f %8.3f" % (
        r["scaling"], r["ranks"], r["threads"], r["N"], float(r["wall_s"]), float(r["max_force_s"]),
        float(r["mean_force_s"]), float(r["max_comm_s"]), float(r["max_rank_bytes"]) / 1e6, float(r["work_balance"])))

# Bytes a rank sends per step against its particles: a power law fitted on
# the weak runs with P > 1 (log-log least squares).
pts = [(int(r["N"]) / int(r["ranks"]), float(r["max_rank_bytes"])) for r in rows
       if r["scaling"] == "weak" and int(r["ranks"]) > 1 and float(r["max_rank_bytes"]) > 0]
if len(pts) >= 2:
    xs = [math.log(n) for n, _ in pts]
    ys = [math.log(b) for _, b in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    a = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 1.0
    c = math.exp(my - a * mx)
    print("model: bytes a rank sends per step = %.4g (N/P)^%.3f" % (c, a))
    latency, bandwidth = 2e-6, 10e9  # 2 us, 10 GB/s (100 Gb/s InfiniBand)
    for n, p in ((1e7, 64), (1e8, 256), (1e9, 1024)):
        b = c * (n / p) ** a
        # Per step: the bisection's 64 all-reduces and 4 collectives of the
        # exchange and migration, each log2(P) latencies deep.
        t = (64 + 4) * math.log2(p) * latency + b / bandwidth
        print("  N = %.0e on P = %d: %.3g MB a rank, %.3g ms a step in the network" % (n, p, b / 1e6, 1e3 * t))
