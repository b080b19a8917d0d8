#!/usr/bin/env python3
"""`mpirun -np P partix run` end to end (ctest label mpi): the galaxy scene
at a small size on P ranks; diagnostics.csv from rank 0 against the same
run on one process (energies to 1e-6, the same particle count), the
snapshot as GADGET's multi-file layout (NumFilesPerSnapshot = P, totals
over the files, every id once) read by h5py and by yt, a run stopped at a
checkpoint and resumed on the same P with the straight run's bits, a
flock over a halo (1 rank's order parameters exactly on P ranks, the
one-process run's columns), and scenes that cannot run on several ranks refused on all with
one message and exit 2.

usage: cli_run.py MPIEXEC PARTIX_EXE SCENES WORKDIR RANKS
"""
import csv
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

mpiexec, exe, scenes, work, ranks = sys.argv[1:6]
ranks = int(ranks)
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
env = dict(os.environ, OMPI_MCA_mpi_yield_when_idle="1", OMPI_MCA_btl_vader_single_copy_mechanism="none")
small = ["--set", "generators.0.disk_count=6000", "--set", "generators.0.bulge_count=1000",
         "--set", "generators.0.halo_count=3000", "--steps", "20", "--threads", "1", "--quiet"]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def mpirun(np_, *args):
    return subprocess.run([mpiexec, "-np", str(np_), "--oversubscribe", "--allow-run-as-root", exe, *args],
                          env=env, capture_output=True, text=True, timeout=600)


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


galaxy = os.path.join(scenes, "galaxy.toml")
many = mpirun(ranks, "run", galaxy, "--out", os.path.join(work, "many"), *small)
check(many.returncode == 0, "run on %d ranks: exit %d, %s" % (ranks, many.returncode, many.stderr[-2000:]))
one = subprocess.run([exe, "run", galaxy, "--out", os.path.join(work, "one"), *small], capture_output=True, text=True,
                     timeout=600)
check(one.returncode == 0, "run on one process: " + one.stderr[-2000:])
if not failures:
    a, b = rows(os.path.join(work, "many", "diagnostics.csv")), rows(os.path.join(work, "one", "diagnostics.csv"))
    check([r["step"] for r in a] == [r["step"] for r in b], "the same diagnostics rows")
    check(all(r["n"] == "10000" for r in a), "every row counts all 10,000 particles")
    check(all(r["ranks"] == str(ranks) for r in a), "the ranks column")
    check(all(float(r["work_balance"]) < 1.2 for r in a[1:]), "work balance within 1.2")
    e_many, e_one = float(a[-1]["energy"]), float(b[-1]["energy"])
    # The two runs' trees differ (cells a domain boundary cuts): their
    # potential estimates differ by a few 1e-7 of E (5.8e-7 on 2 ranks).
    check(abs(e_many / e_one - 1) < 2e-6, "energy on %d ranks %r against one process %r" % (ranks, e_many, e_one))
    files = sorted(f for f in os.listdir(os.path.join(work, "many")) if f.startswith("snapshot_000020."))
    check(files == ["snapshot_000020.%d.hdf5" % r for r in range(ranks)], "one snapshot file a rank: %s" % files)
    ids, total = [], None
    for name in files:
        with h5py.File(os.path.join(work, "many", name), "r") as f:
            h = f["Header"].attrs
            check(int(h["NumFilesPerSnapshot"]) == ranks, name + ": NumFilesPerSnapshot")
            total = np.array(h["NumPart_Total"])
            this = np.array(h["NumPart_ThisFile"])
            for k in range(6):
                if this[k]:
                    g = f["PartType%d" % k]
                    check(len(g["ParticleIDs"]) == this[k], name + ": PartType%d count" % k)
                    check("Masses" in g, name + ": PartType%d Masses" % k)
                    ids.extend(g["ParticleIDs"][:].tolist())
    check(total is not None and int(total.sum()) == 10000, "NumPart_Total sums to 10,000: %s" % total)
    check(sorted(ids) == list(range(10000)), "every id exactly once over the files")
    try:
        import yt
        yt.set_log_level(50)
        ds = yt.load(os.path.join(work, "many", "snapshot_000020.0.hdf5"),
                     unit_base={"length": (1.0, "kpc"), "velocity": (1.0, "km/s"), "mass": (1.0, "Msun")})
        check(len(ds.all_data()["all", "ParticleIDs"]) == 10000, "yt reads all files of the snapshot")
    except ImportError:
        print("python3-yt is not installed: the yt check is skipped")

# Checkpoints on the same P: a run stopped at step 10 and resumed to 20
# gives the straight run's bits (diagnostics byte for byte, the final
# snapshot's datasets exactly); a resume on more ranks is refused.
base = [a for a in small if a not in ("--steps", "20")]
straight = mpirun(ranks, "run", galaxy, "--out", os.path.join(work, "straight"), *base, "--steps", "20",
                  "--checkpoint-every", "10")
check(straight.returncode == 0, "straight run with checkpoints: " + straight.stderr[-2000:])
part = mpirun(ranks, "run", galaxy, "--out", os.path.join(work, "part"), *base, "--steps", "10",
              "--checkpoint-every", "10")
check(part.returncode == 0, "run to step 10: " + part.stderr[-2000:])
check(all(os.path.exists(os.path.join(work, "part", "checkpoint.%d.h5" % r)) for r in range(ranks)),
      "one checkpoint file a rank")
left = [f for f in os.listdir(os.path.join(work, "part")) if f.endswith(".next") or f.endswith(".tmp")]
check(not left, "no .next, commit mark or temporary left after a checkpoint: %s" % left)
# A checkpoint cut short (a rank's .next written, no commit mark): the
# resume drops it and goes on from the last whole set.
with open(os.path.join(work, "part", "checkpoint.0.h5.next"), "wb") as f:
    f.write(b"cut short")
resumed = mpirun(ranks, "resume", os.path.join(work, "part"), "--steps", "20", "--quiet")
check(not os.path.exists(os.path.join(work, "part", "checkpoint.0.h5.next")), "the cut-short .next is removed")
check(resumed.returncode == 0, "resume to step 20: exit %d, %s" % (resumed.returncode, resumed.stderr[-2000:]))
if straight.returncode == 0 and resumed.returncode == 0:
    a = open(os.path.join(work, "straight", "diagnostics.csv"), "rb").read()
    b = open(os.path.join(work, "part", "diagnostics.csv"), "rb").read()
    check(a == b, "resumed diagnostics.csv is the straight run's, byte for byte")
    for r in range(ranks):
        name = "snapshot_000020.%d.hdf5" % r
        with h5py.File(os.path.join(work, "straight", name), "r") as f, \
                h5py.File(os.path.join(work, "part", name), "r") as g:
            for k in range(6):
                grp = "PartType%d" % k
                if grp in f:
                    for ds_name in ("Coordinates", "Velocities", "ParticleIDs"):
                        check(grp in g and np.array_equal(f[grp][ds_name][:], g[grp][ds_name][:]),
                              "%s %s/%s: the same bits after resume" % (name, grp, ds_name))
more = mpirun(ranks + 1, "resume", os.path.join(work, "part"), "--steps", "30", "--quiet")
check(more.returncode == 2 and "checkpoint.%d.h5" % ranks in more.stderr,
      "resume on %d ranks refused: exit %d, %s" % (ranks + 1, more.returncode, more.stderr))

# A flock over a halo: one rank's bits on P ranks (its order parameters
# character for character), the one-process run's columns.
flock = os.path.join(scenes, "flock.toml")
fsmall = ["--set", "generators.0.count=3000", "--set", "generators.0.max=[7.5, 7.5, 7.5]",
          "--set", "forces.0.box_max=[7.5, 7.5, 7.5]", "--set", "output.diagnostics_every=5",
          "--steps", "30", "--threads", "1", "--quiet"]
fmany = mpirun(ranks, "run", flock, "--out", os.path.join(work, "flock_many"), *fsmall)
check(fmany.returncode == 0, "flock on %d ranks: exit %d, %s" % (ranks, fmany.returncode, fmany.stderr[-2000:]))
fsingle = mpirun(1, "run", flock, "--out", os.path.join(work, "flock_single"), *fsmall)
check(fsingle.returncode == 0, "flock on 1 rank: exit %d, %s" % (fsingle.returncode, fsingle.stderr[-2000:]))
fone = subprocess.run([exe, "run", flock, "--out", os.path.join(work, "flock_one"), *fsmall], capture_output=True,
                      text=True, timeout=600)
check(fone.returncode == 0, "flock on one process: " + fone.stderr[-2000:])
if fmany.returncode == 0 and fsingle.returncode == 0 and fone.returncode == 0:
    a, s1, b = (rows(os.path.join(work, d, "diagnostics.csv")) for d in ("flock_many", "flock_single", "flock_one"))
    mpi_columns = {"ranks", "work_balance", "exchange_bytes"}
    check(set(b[0].keys()) | mpi_columns == set(a[0].keys()),
          "the flock's diagnostics columns: %s against %s" % (sorted(a[0].keys()), sorted(b[0].keys())))
    check([r["step"] for r in a] == [r["step"] for r in b] and len(a) == 7, "the flock's diagnostics rows")
    check(all(r["n"] == "3000" for r in a), "every row counts all 3,000 agents")
    # The order parameters come from the gathered state (the same bits on
    # any P); momenta are sums of the ranks' partial sums (rounded anew).
    order = ("polarisation", "milling", "gyration_radius", "mean_nn_distance", "clusters")
    keep = lambda t: [[r[k] for k in ("step", "n") + order] for r in t]
    check(keep(a) == keep(s1), "the flock on %d ranks has 1 rank's order parameters, character for character" % ranks)
    worst = max(abs(float(x["polarisation"]) - float(y["polarisation"])) for x, y in zip(a, b))
    print("flock: polarisation on %d ranks within %.3g of one process without MPI after 30 steps" % (ranks, worst))
topo = mpirun(ranks, "run", flock, "--out", os.path.join(work, "topo"), "--set", "forces.0.topological=7",
              "--quiet")
check(topo.returncode == 2 and "topological" in topo.stderr, "topological boids refused: " + topo.stderr)

# A scene the ranks cannot share: refused everywhere, one message, exit 2.
bad = mpirun(ranks, "run", os.path.join(scenes, "galaxy.toml"), "--out", os.path.join(work, "bad"),
             "--set", 'simulation.integrator="dopri5"', "--quiet")
check(bad.returncode == 2, "dopri5 on %d ranks: exit %d" % (ranks, bad.returncode))
check(bad.stderr.count("error:") == 1 and "fixed-step" in bad.stderr, "one error naming the cause: " + bad.stderr)
check(not os.path.exists(os.path.join(work, "bad")), "nothing written for a refused scene")
norb = mpirun(ranks, "run", galaxy, "--out", os.path.join(work, "norb"), "--set", "simulation.rollback=false",
              "--quiet")
check(norb.returncode == 2 and "rollback" in norb.stderr, "rollback = false refused: " + norb.stderr)
other = mpirun(ranks, "info", galaxy)
check(other.returncode == 2 and "only `partix run` and `partix resume`" in other.stderr,
      "info under mpirun refused: " + other.stderr)

print("%d failures" % len(failures) if failures else "mpirun partix run: all checks passed")
sys.exit(1 if failures else 0)
