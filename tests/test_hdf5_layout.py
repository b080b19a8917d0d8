#!/usr/bin/env python3
"""HDF5 snapshots seen from outside: h5py checks the GADGET-4 layout, the
dtypes, the VTKHDF view and the values (against the CSV snapshot of the same
run), and that malformed files are refused with what was wrong. With --yt,
yt.load reads positions and ids (exit 77, skipped, when yt is missing).

usage: test_hdf5_layout.py PARTIX_EXE WORKDIR [--yt]
"""
import os
import shutil
import subprocess
import sys

import numpy as np

exe, work = sys.argv[1], sys.argv[2]
check_yt = "--yt" in sys.argv[3:]
if check_yt:
    try:
        import yt  # noqa: F401
    except ImportError:
        print("python3-yt is not installed: the yt check is skipped")
        sys.exit(77)
import h5py  # the README's set-up installs python3-h5py

shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)

SCENE = """
name = "layout"
[simulation]
dt = 0.001
[units]
length_in_cm = 3.085678e21
mass_in_g = 1.989e43
velocity_in_cm_per_s = 1e5
[particles]
radius = 0.01
[output]
snapshot_every = 3
[[forces]]
type = "gravity"
[[generators]]
type = "plummer"
count = 300
[[bodies]]
position = [1, 2, 3]
velocity = [0.1, 0, 0]
mass = 0.25
set = { charge = -2.0 }
"""
scene = os.path.join(work, "layout.toml")
with open(scene, "w") as f:
    f.write(SCENE)

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    return subprocess.run([exe, *args], capture_output=True, text=True)


for fmt in ("hdf5", "csv"):
    r = run("run", scene, "--steps", "3", "--quiet", "--set", "output.format=" + fmt, "--out",
            os.path.join(work, fmt))
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        sys.exit(1)

path = os.path.join(work, "hdf5", "snapshot_000003.hdf5")
n = 301
with h5py.File(path, "r") as f:
    h = f["Header"].attrs
    for name in ("NumPart_ThisFile", "NumPart_Total"):
        check(h[name].dtype == np.uint64 and h[name].shape == (6,), name + " uint64[6]")
        check(list(h[name]) == [0, n, 0, 0, 0, 0], name + " counts")
    check(h["MassTable"].dtype == np.float64 and h["MassTable"].shape == (6,), "MassTable float64[6]")
    check(h["MassTable"][1] == 0.0, "MassTable[1] = 0 when masses differ")
    for name in ("Time", "Redshift", "BoxSize", "Omega0", "OmegaLambda", "HubbleParam"):
        check(np.asarray(h[name]).dtype == np.float64, name + " float64")
    check(np.asarray(h["NumFilesPerSnapshot"]).dtype == np.int32 and h["NumFilesPerSnapshot"] == 1,
          "NumFilesPerSnapshot int32 1")
    check(h["Omega0"] == 0 and h["OmegaLambda"] == 0 and h["HubbleParam"] == 1, "non-cosmological values")
    check(abs(h["Time"] - 0.003) < 1e-15, "Time")
    p = f["Parameters"].attrs
    check(p["UnitLength_in_cm"] == 3.085678e21, "UnitLength_in_cm")
    check(p["UnitMass_in_g"] == 1.989e43, "UnitMass_in_g")
    check(p["UnitVelocity_in_cm_per_s"] == 1e5, "UnitVelocity_in_cm_per_s")
    g = f["PartType1"]
    for name in ("Coordinates", "Velocities", "Acceleration"):
        check(g[name].dtype == np.float64 and g[name].shape == (n, 3), name + " (N, 3) float64")
    check(g["ParticleIDs"].dtype == np.uint64 and g["ParticleIDs"].shape == (n,), "ParticleIDs (N) uint64")
    for name in ("Masses", "Radius", "Charge"):
        check(name in g and g[name].shape == (n,), name + " (N)")
    v = f["VTKHDF"]
    check(list(v.attrs["Version"]) == [1, 0], "VTKHDF Version 1.0")
    t = v.attrs["Type"]
    check((t.decode() if isinstance(t, bytes) else t) == "UnstructuredGrid", "VTKHDF Type")
    check(v["Points"] == g["Coordinates"], "Points is a hard link to Coordinates")
    check(v["PointData/Velocities"] == g["Velocities"], "PointData/Velocities is a link")
    check(list(v["NumberOfPoints"]) == [n] and list(v["NumberOfCells"]) == [n], "VTKHDF counts")
    check(np.array_equal(v["Connectivity"][:], np.arange(n)), "Connectivity 0..N-1")
    check(np.array_equal(v["Offsets"][:], np.arange(n + 1)), "Offsets 0..N")
    check(np.all(v["Types"][:] == 1), "VTK_VERTEX cells")
    # The same values as the CSV snapshot of the same run, to the bit.
    csv = np.genfromtxt(os.path.join(work, "csv", "snapshot_000003.csv"), delimiter=",", names=True)
    check(np.array_equal(csv["id"].astype(np.uint64), g["ParticleIDs"][:]), "ids equal the CSV's")
    for k, c in enumerate("xyz"):
        check(np.array_equal(csv[c], g["Coordinates"][:, k]), c + " equals the CSV's")
        check(np.array_equal(csv["v" + c], g["Velocities"][:, k]), "v" + c + " equals the CSV's")
        check(np.array_equal(csv["a" + c], g["Acceleration"][:, k]), "a" + c + " equals the CSV's")
    check(np.array_equal(csv["mass"], g["Masses"][:]), "masses equal the CSV's")
    check(np.array_equal(csv["charge"], g["Charge"][:]), "charges equal the CSV's")

# A galaxy's components: disk, bulge and halo as PartType2, 3 and 1, each
# with its MassTable entry, and a VTKHDF view that concatenates them.
GALAXY = """
[[forces]]
type = "gravity"
[[generators]]
type = "disk_galaxy"
disk_count = 300
disk_mass = 1.0
bulge_count = 50
bulge_mass = 0.2
halo_count = 100
halo_mass = 4.0
"""
gscene = os.path.join(work, "galaxy.toml")
with open(gscene, "w") as f:
    f.write(GALAXY)
r = run("run", gscene, "--steps", "2", "--quiet", "--out", os.path.join(work, "galaxy"))
check(r.returncode == 0, "galaxy run: " + r.stderr)
gpath = os.path.join(work, "galaxy", "snapshot_000002.hdf5")
with h5py.File(gpath, "r") as f:
    h = f["Header"].attrs
    check(list(h["NumPart_ThisFile"]) == [0, 100, 300, 50, 0, 0], "PartType counts: halo 1, disk 2, bulge 3")
    check(np.allclose(h["MassTable"][1:4], [4.0 / 100, 1.0 / 300, 0.2 / 50], rtol=1e-15), "MassTable per type")
    check("Masses" not in f["PartType2"], "no Masses when each type has one mass")
    pts = f["VTKHDF/Points"][:]
    cat = np.concatenate([f["PartType%d/Coordinates" % k][:] for k in (1, 2, 3)])
    check(np.array_equal(pts, cat), "VTKHDF Points concatenate the PartType groups")
    check(np.array_equal(f["VTKHDF/PointData/PartType"][:], np.repeat([1, 2, 3], [100, 300, 50])),
          "VTKHDF PointData/PartType")
    check(list(f["VTKHDF/NumberOfPoints"]) == [450], "VTKHDF counts every type")
    ids = np.concatenate([f["PartType%d/ParticleIDs" % k][:] for k in (1, 2, 3)])
    check(np.array_equal(np.sort(ids), np.arange(450)), "every id once")

if check_yt:
    import yt

    gds = yt.load(gpath)
    gad = gds.all_data()
    for k, n in ((1, 100), (2, 300), (3, 50)):
        check(len(gad["PartType%d" % k, "ParticleIDs"]) == n, "yt reads PartType%d" % k)

    ds = yt.load(path)
    ad = ds.all_data()
    with h5py.File(path, "r") as f:
        x = f["PartType1/Coordinates"][:]
        ids = f["PartType1/ParticleIDs"][:]
    got = ad["PartType1", "Coordinates"].to_value("code_length")
    order = np.argsort(ad["PartType1", "ParticleIDs"].d)
    check(np.allclose(got[order], x[np.argsort(ids)], rtol=0, atol=1e-12), "yt reads the positions")
    check(np.array_equal(np.sort(ad["PartType1", "ParticleIDs"].d.astype(np.uint64)), np.sort(ids)), "yt reads the ids")
    # yt 4.1 takes GADGET units from the caller (unit_base), not the file.
else:
    # Malformed files: each refused by `partix validate` with what was wrong.
    def bad(name, make, expected):
        fpath = os.path.join(work, name + ".hdf5")
        with h5py.File(fpath, "w") as f:
            make(f)
        s = os.path.join(work, name + ".toml")
        with open(s, "w") as f:
            f.write('[[generators]]\ntype = "file"\npath = "%s.hdf5"\n' % name)
        r = run("validate", s)
        out = r.stdout + r.stderr
        check(r.returncode == 2 and expected in out and name + ".toml:3" in out,
              "%s: expected exit 2 with '%s', got %d: %s" % (name, expected, r.returncode, out.strip()))

    def part(f, n=4, coords=None, vel=None, masses=True):
        g = f.create_group("PartType1")
        g["Coordinates"] = np.zeros((n, 3)) if coords is None else coords
        if vel is not None:
            g["Velocities"] = vel
        if masses:
            g["Masses"] = np.ones(n)
        return g

    bad("short_velocities", lambda f: part(f, vel=np.zeros((3, 3))), "Velocities: 3 rows")
    bad("wrong_shape", lambda f: part(f, coords=np.zeros((4, 2))), "expected shape (N, 3), got (4, 2)")
    bad("nan", lambda f: part(f, coords=np.array([[0, 0, 0], [np.nan, 0, 0]])), "row 1 is not finite")
    bad("no_coordinates", lambda f: f.create_group("PartType1").create_dataset("Masses", data=np.ones(2)),
        "Coordinates: missing")
    bad("no_groups", lambda f: f.create_group("Header"), "no /PartType0 ... /PartType5 group")
    bad("no_mass", lambda f: part(f, masses=False), "no Masses dataset and /Header MassTable[1] = 0")

    def numpart(f):
        f.create_group("Header").attrs["NumPart_ThisFile"] = np.array([0, 5, 0, 0, 0, 0], dtype=np.uint32)
        part(f)

    bad("numpart", numpart, "NumPart_ThisFile[1] = 5 but /PartType1/Coordinates has 4 rows")

    # GADGET's own float32 files read as they are.
    fpath = os.path.join(work, "gadget32.hdf5")
    with h5py.File(fpath, "w") as f:
        hd = f.create_group("Header")
        hd.attrs["NumPart_ThisFile"] = np.array([0, 2, 0, 0, 0, 0], dtype=np.uint32)
        hd.attrs["MassTable"] = np.array([0, 0.5, 0, 0, 0, 0])
        g = f.create_group("PartType1")
        g["Coordinates"] = np.array([[0.1, 0.2, 0.3], [1, 2, 3]], dtype=np.float32)
        g["Velocities"] = np.zeros((2, 3), dtype=np.float32)
        g["ParticleIDs"] = np.array([7, 9], dtype=np.uint32)
    s = os.path.join(work, "gadget32.toml")
    with open(s, "w") as f:
        f.write('[[generators]]\ntype = "file"\npath = "gadget32.hdf5"\n')
    r = run("run", s, "--steps", "0", "--quiet", "--set", "output.format=csv", "--out", os.path.join(work, "g32"))
    check(r.returncode == 0, "a float32 GADGET file runs: " + r.stderr)
    if r.returncode == 0:
        out = np.genfromtxt(os.path.join(work, "g32", "snapshot_000000.csv"), delimiter=",", names=True)
        check(out["x"][0] == float(np.float32(0.1)), "float32 positions kept as they are")

    # bench/plot_diagnostics.py draws the run's diagnostics.
    plot = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bench", "plot_diagnostics.py")
    png = os.path.join(work, "diagnostics.png")
    r = subprocess.run([sys.executable, plot, os.path.join(work, "hdf5", "diagnostics.csv"), "-o", png],
                       capture_output=True, text=True)
    check(r.returncode == 0 and open(png, "rb").read(4) == b"\x89PNG", "plot_diagnostics.py: " + r.stderr)
    r = subprocess.run([sys.executable, plot, scene, "-o", png], capture_output=True, text=True)
    check(r.returncode != 0 and "not a partix diagnostics file" in r.stderr, "plot_diagnostics.py refuses a non-CSV")

if failures:
    print("%d check(s) failed" % len(failures))
    sys.exit(1)
print("all checks passed")
