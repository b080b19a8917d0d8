"""examples/python runs as the README shows it."""

import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).parents[2]


def test_plummer_example(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples/python/plummer.py"), "--n", "2000", "--steps", "20", "--out",
         str(tmp_path)], capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"), timeout=300)
    assert out.returncode == 0, out.stderr
    e0 = float(re.search(r"E0 = (-?[0-9.]+)", out.stdout).group(1))
    drift = float(re.search(r"max \|dE/E\| = ([0-9.e+-]+)", out.stdout).group(1))
    # The sampled sphere is the Plummer model in virial units: E = -1/4
    # (softening and the 1e-3 of the mass left out shift it by ~3%).
    assert abs(e0 + 0.25) < 0.02, out.stdout
    assert drift < 1e-3, out.stdout
    png = (tmp_path / "plummer.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10000
