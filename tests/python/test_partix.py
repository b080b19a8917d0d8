"""The Python module against the engine: views, scenes from dicts, errors,
callbacks, signals and the GIL. Run by ctest (python.pytest) with the build
tree's module on PYTHONPATH."""

import _thread
import gc
import os
import pathlib
import signal
import threading
import time
import tomllib

import numpy as np
import pytest

import partix

SCENES = pathlib.Path(os.environ.get("PARTIX_SCENES", pathlib.Path(__file__).parents[2] / "scenes"))


def plummer(n=2000, solver="barnes-hut", **simulation):
    sim = {"dt": 0.01, "steps": 10, "integrator": "leapfrog", "seed": 3}
    sim.update(simulation)
    return {
        "name": "small plummer",
        "simulation": sim,
        "forces": [{"type": "gravity", "solver": solver, "softening": 0.05}],
        "generators": [{"type": "plummer", "count": n, "mass": 1.0, "scale_radius": 0.589}],
    }


def falling(n=50, **simulation):
    """Bodies at rest in a uniform field, no particles placed: added from NumPy."""
    sim = {"dt": 0.01, "steps": 10, "integrator": "leapfrog"}
    sim.update(simulation)
    return {"simulation": sim}


def bits(a):
    return np.ascontiguousarray(a).view(np.uint64)


# --- views ----------------------------------------------------------------


def test_positions_are_a_strided_view_of_the_soa_blocks():
    sim = partix.Simulation(plummer(500))
    x = sim.positions
    assert x.shape == (500, 3)
    assert x.dtype == np.float64
    # Component blocks stride apart: no copy, the engine's own layout.
    assert x.strides[0] == 8 and x.strides[1] >= 8 * 500
    assert not x.flags.c_contiguous
    assert np.shares_memory(x, sim.positions)
    assert not np.shares_memory(x, sim.velocities)
    assert sim.ids.dtype == np.uint64
    assert list(sim.ids[:5]) == [0, 1, 2, 3, 4]


def test_writes_through_views_reach_the_store():
    sim = partix.Simulation(plummer(300, solver="direct"))
    rng = np.random.default_rng(7)
    v = sim.velocities
    v[:] = rng.normal(size=(300, 3))
    x = sim.positions
    d = sim.diagnostics()
    vv = np.asarray(sim.velocities)
    m = 1.0 / 300  # the Plummer generator's mass is the total
    assert d["kinetic"] == pytest.approx(0.5 * m * np.sum(vv * vv), rel=1e-13)
    assert d["momentum"] == pytest.approx(tuple(m * vv.sum(axis=0)), rel=1e-12, abs=1e-15)
    L = m * np.cross(np.asarray(x), vv).sum(axis=0)
    assert d["angular_momentum"] == pytest.approx(tuple(L), rel=1e-12, abs=1e-15)


def test_a_written_state_is_what_the_next_step_starts_from():
    # A steps once (its accelerations are then cached), is scaled through
    # its views and steps on; B is built from the scaled state. Stale cached
    # accelerations in A would change its bits.
    a = partix.Simulation(plummer(400, solver="direct"))
    a.step(1)
    a.positions[:] *= 1.1
    a.velocities[:] *= 0.9
    x0, v0 = a.positions.copy(), a.velocities.copy()
    b = partix.Simulation(
        {"simulation": {"dt": 0.01, "integrator": "leapfrog"}, "particles": {"mass": a.uniform_mass},
         "forces": [{"type": "gravity", "solver": "direct", "softening": 0.05}]})
    b.add_particles(x0, v0)
    a.step(5)
    b.step(5)
    assert np.array_equal(bits(a.positions), bits(b.positions))
    assert np.array_equal(bits(a.velocities), bits(b.velocities))


def test_read_only_arrays():
    sim = partix.Simulation(plummer(100))
    with pytest.raises(ValueError):
        sim.ids[0] = 5
    with pytest.raises(ValueError):
        sim.accelerations[0, 0] = 1.0
    with pytest.raises(partix.Error, match="uniform mass"):
        sim.masses  # noqa: B018 (one mass: no array)
    with pytest.raises(ValueError, match="no attribute"):
        sim.array("colour")


def test_a_stale_view_raises_and_never_reads_freed_memory():
    sim = partix.Simulation(falling())
    sim.add_particles(np.zeros((10, 3)))
    x = sim.positions
    before = x.copy()
    plain = np.asarray(x)  # a plain ndarray over the same block: unchecked
    # Growth reallocates every block.
    sim.add_particles(np.ones((5000, 3)))
    for use in (lambda: x[0], lambda: np.sum(x), lambda: x + 1, lambda: repr(x), lambda: x.tolist(),
                lambda: x.__setitem__(0, 1.0), lambda: len(x)):
        with pytest.raises(partix.StaleViewError, match="stale"):
            use()
    with pytest.raises(partix.StaleViewError):
        x += 1
    # The old block stays allocated while a view holds it, unchanged.
    assert np.array_equal(plain, before)
    assert sim.positions.shape == (5010, 3)
    # A step commits into fresh blocks: views of before the step are stale.
    v = sim.velocities
    sim.step(1)
    with pytest.raises(partix.StaleViewError):
        v[0]
    # Slices are views: they go stale with their array.
    s = sim.positions[:, 2]
    sim.step(1)
    with pytest.raises(partix.StaleViewError):
        s.sum()
    # A view outliving its simulation.
    y = sim.positions
    del sim
    gc.collect()
    with pytest.raises(partix.StaleViewError, match="gone"):
        y[0]


def test_results_of_views_are_plain_arrays():
    sim = partix.Simulation(plummer(100))
    r = np.linalg.norm(sim.positions, axis=1)
    s = sim.positions * 2.0
    inner = sim.positions[r < 1.0]  # boolean indexing copies
    picked = sim.velocities[[0, 5, 7]]
    sim.step(1)
    for a in (r, s, inner, picked):
        assert type(a) is np.ndarray
        assert np.all(np.isfinite(a))
    assert s.shape == (100, 3) and picked.shape == (3, 3) and inner.shape[1] == 3
    assert "N = 100" in repr(sim)


# --- scenes ---------------------------------------------------------------


def test_a_dict_scene_and_its_toml_file_give_the_same_bits():
    path = SCENES / "plummer.toml"
    with open(path, "rb") as f:
        tables = tomllib.load(f)
    tables["generators"][0]["count"] = 3000
    from_file = partix.Simulation(path, set=["generators.0.count=3000"])
    from_dict = partix.Simulation(tables)
    from_keywords = partix.Simulation(**tables)
    for sim in (from_file, from_dict, from_keywords):
        sim.step(5)
    assert from_file.n == 3000
    for other in (from_dict, from_keywords):
        assert np.array_equal(bits(from_file.positions), bits(other.positions))
        assert np.array_equal(bits(from_file.velocities), bits(other.velocities))
        assert from_file.diagnostics() == other.diagnostics()


def test_numpy_values_in_a_dict():
    scene = plummer(200)
    scene["simulation"]["dt"] = np.float64(0.01)
    scene["generators"][0]["count"] = np.int64(200)
    scene["forces"][0]["softening"] = np.array(0.05)
    sim = partix.Simulation(scene)
    assert sim.n == 200 and sim.dt == 0.01


@pytest.mark.parametrize("scene, key, expected", [
    ({"simulation": {"dt": "fast"}}, "simulation.dt", "expected a number"),
    ({"simulation": {"dt": -1.0}}, "simulation.dt", "> 0"),
    ({"simulation": {"dtt": 0.1}}, "dtt", "unknown key"),
    ({"simulation": {"dt": None}}, "simulation.dt", "no scene value"),
    ({"forces": [{"type": "gravity", "theta": 9.0, "solver": "barnes-hut"}]}, "forces", "theta"),
    ({"generators": [{"type": "plumber", "count": 10}]}, "type", "plummer"),
])
def test_bad_input_raises_scene_error_with_key_and_expectation(scene, key, expected):
    with pytest.raises(partix.SceneError) as e:
        partix.Simulation(scene)
    message = str(e.value)
    assert message.startswith("scene dict: ")
    assert key in message and expected in message, message


def test_bad_files_and_overrides_raise_scene_error(tmp_path):
    with pytest.raises(partix.SceneError, match="cannot open"):
        partix.Simulation(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[simulation]\ndt = -2\n")
    with pytest.raises(partix.SceneError, match=r"bad.toml:2:\d+: key 'simulation.dt'"):
        partix.Simulation(bad)
    with pytest.raises(partix.SceneError, match="--set"):
        partix.Simulation(SCENES / "kepler.toml", set=["simulation.dt"])


def test_run_and_run_until_land_on_the_time():
    sim = partix.Simulation(falling(dt=0.03))
    sim.add_particles(np.zeros((3, 3)))
    sim.add_kernel("uniform", g=[0.0, 0.0, -1.0])
    sim.run_until(0.1)
    assert sim.time == 0.1
    assert sim.positions[:, 2] == pytest.approx(-0.5 * 0.1**2, rel=1e-12)
    scene = falling()
    scene["simulation"].pop("steps")
    scene["simulation"]["t_end"] = 0.25
    sim = partix.Simulation(scene)
    sim.run()
    assert sim.time == 0.25


# --- particles and kernels from Python ------------------------------------


def test_add_particles_from_numpy():
    sim = partix.Simulation(falling())
    rng = np.random.default_rng(1)
    x = rng.normal(size=(20, 3))
    v = rng.normal(size=(20, 3))
    assert sim.add_particles(x, v) == 0
    with pytest.raises(partix.Error, match="uniform mass"):
        sim.masses  # noqa: B018 (no mass array yet)
    assert sim.add_particles(x[:4], masses=[2.0, 3.0, 4.0, 5.0]) == 20
    m = sim.masses
    assert np.array_equal(m[:20], np.full(20, sim.uniform_mass))
    assert np.array_equal(m[20:], [2.0, 3.0, 4.0, 5.0])
    assert np.array_equal(sim.positions[:20], x) and np.array_equal(sim.velocities[:20], v)
    assert np.all(sim.velocities[20:] == 0.0)
    assert list(sim.ids) == list(range(24))
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        sim.add_particles(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="rows"):
        sim.add_particles(np.zeros((4, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="> 0"):
        sim.add_particles(np.zeros((1, 3)), masses=[-1.0])
    with pytest.raises(partix.Error, match="radius"):
        sim.add_particles(np.zeros((1, 3)), radii=[0.1])
    assert sim.n == 24


def test_add_kernel_is_validated_as_in_a_file():
    sim = partix.Simulation(falling())
    sim.add_particles(np.zeros((2, 3)))
    with pytest.raises(partix.SceneError, match=r"forces\[0\]|g"):
        sim.add_kernel("uniform", g=[0.0, 1.0])
    with pytest.raises(partix.SceneError, match="unknown key"):
        sim.add_kernel("uniform", gee=[0.0, 0.0, 1.0])
    assert sim.kernels == []
    sim.add_kernel("uniform", g=[0.0, 0.0, -2.0])
    sim.step(10)
    assert sim.kernels == ["uniform_field"]
    assert sim.velocities[:, 2] == pytest.approx(-2.0 * sim.time, rel=1e-13)


def test_python_force_matches_the_builtin_uniform_field():
    g = np.array([0.3, 0.0, -9.81])
    rng = np.random.default_rng(2)
    x = rng.normal(size=(100, 3))
    v = rng.normal(size=(100, 3))
    m = rng.uniform(0.5, 2.0, size=100)

    def make():
        sim = partix.Simulation(falling(integrator="rk4"))
        sim.add_particles(x, v, masses=m)
        return sim

    builtin = make()
    builtin.add_kernel("uniform", g=list(g))
    by_acceleration = make()
    by_acceleration.add_force(lambda t, x, v: np.broadcast_to(g, x.shape), accelerations=True)
    by_force = make()
    by_force.add_force(lambda t, x, v: m[:, None] * g)
    assert by_force.kernels == ["python"]
    for sim in (builtin, by_acceleration, by_force):
        sim.step(50)
    assert np.array_equal(bits(builtin.positions), bits(by_acceleration.positions))
    np.testing.assert_allclose(by_force.positions, builtin.positions, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(by_force.velocities, builtin.velocities, rtol=1e-14, atol=1e-14)
    # And the physics: x = x0 + v0 t + g t^2 / 2 (rk4 is exact on it).
    t = builtin.time
    np.testing.assert_allclose(builtin.positions, x + v * t + 0.5 * g * t * t, rtol=1e-12, atol=1e-12)


def test_a_failing_python_force_leaves_the_last_state():
    sim = partix.Simulation(falling())
    sim.add_particles(np.zeros((5, 3)))
    calls = []

    def force(t, x, v):
        calls.append(t)
        if len(calls) > 3:
            raise RuntimeError("boom")
        return np.zeros_like(x)

    sim.add_force(force)
    with pytest.raises(RuntimeError, match="boom"):
        sim.step(10)
    # Leapfrog's first step evaluates twice: steps 1 and 2 took three calls.
    assert sim.step_index == 2
    assert np.all(np.isfinite(sim.positions))
    sim2 = partix.Simulation(falling())
    sim2.add_particles(np.zeros((5, 3)))
    sim2.add_force(lambda t, x, v: np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"shape \(5, 3\)"):
        sim2.step(1)
    assert sim2.step_index == 0


# --- threads, the GIL and signals -----------------------------------------


def test_one_thread_and_two_give_the_same_bits():
    one = partix.Simulation(plummer(3000), threads=1)
    two = partix.Simulation(plummer(3000), threads=2)
    one.step(5)
    two.step(5)
    assert np.array_equal(bits(one.positions), bits(two.positions))


def test_the_gil_is_released_while_stepping():
    sim = partix.Simulation(plummer(3000))
    worker = threading.Thread(target=sim.step, args=(300,))
    ticks = 0
    worker.start()
    start = time.monotonic()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    elapsed = time.monotonic() - start
    worker.join()
    assert sim.step_index == 300
    # Held for the whole call, the GIL would have let this loop run at most
    # at the 20 ms signal checks.
    assert elapsed > 0.2 and ticks > elapsed / 0.01, (ticks, elapsed)


@pytest.mark.parametrize("how", ["interrupt_main", "sigint"])
def test_ctrl_c_returns_control_with_the_state_intact(how):
    sim = partix.Simulation(plummer(500))
    if how == "interrupt_main":
        timer = threading.Timer(0.3, _thread.interrupt_main)
    else:
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sim.step(10**9)
    timer.join()
    assert time.monotonic() - start < 5.0
    done = sim.step_index
    assert 0 < done < 10**9
    assert sim.time == pytest.approx(done * 0.01, rel=1e-12)
    assert np.all(np.isfinite(sim.positions))
    e = sim.diagnostics()
    assert e["step"] == done and e["n"] == 500
    sim.step(1)
    assert sim.step_index == done + 1


# --- what a review found: concurrency, frozen stale blocks, writes noticed --


def test_a_busy_simulation_refuses_other_calls():
    sim = partix.Simulation(plummer(2000))
    worker = threading.Thread(target=sim.step, args=(200,))
    refused = 0
    worker.start()
    while worker.is_alive():
        for call in (lambda: sim.add_particles(np.zeros((1, 3))), lambda: sim.positions, lambda: sim.time,
                     lambda: sim.step(1), lambda: sim.diagnostics()):
            try:
                call()
            except RuntimeError as e:
                assert "busy" in str(e)
                refused += 1
        time.sleep(0.001)
    worker.join()
    assert sim.step_index == 200 and sim.n == 2000
    assert refused > 0
    # A view taken before, used during the step, raises too.
    x = sim.positions
    seen = []

    def force(t, xs, vs):
        for use in (lambda: x[0], lambda: sim.n):
            try:
                use()
            except RuntimeError as e:
                seen.append(str(e))
        return np.zeros_like(xs)

    sim.add_force(force)
    sim.step(1)
    assert len(seen) >= 2 and all("busy" in s for s in seen)


def test_stale_blocks_are_frozen_not_reused():
    sim = partix.Simulation(plummer(300))
    plain = np.asarray(sim.positions)
    before = plain.copy()
    sim.step(3)  # the blocks swap each step: without care the third reuses the first
    assert np.array_equal(plain, before)
    assert not np.shares_memory(plain, sim.positions)
    # Culling compacts every column through shared scratch blocks.
    scene = falling(integrator="semi-implicit-euler")
    scene["cull"] = {"bounds_min": [-1.0, -1.0, -1.0], "bounds_max": [1.0, 1.0, 1.0]}
    sim = partix.Simulation(scene)
    rng = np.random.default_rng(3)
    v = np.zeros((100, 3))
    v[::2, 0] = 1000.0  # half leave at the first step
    sim.add_particles(rng.uniform(-0.5, 0.5, (100, 3)), v, masses=rng.uniform(1, 2, 100))
    m_plain = np.asarray(sim.masses)
    m_before = m_plain.copy()
    sim.step(2)
    assert sim.n == 50
    ids = sim.ids.copy()
    assert np.array_equal(ids, np.arange(1, 100, 2))
    assert np.array_equal(m_plain, m_before)
    m_plain.fill(0.0)  # an old block: nothing live changes
    assert np.array_equal(sim.ids, ids) and np.array_equal(sim.masses, m_before[1::2])


def test_writes_are_noticed_whenever_made():
    def run(scene, write):
        a = partix.Simulation(scene)
        a.step(2)
        write(a)
        x0, v0 = a.positions.copy(), a.velocities.copy()
        b = partix.Simulation(
            {"simulation": dict(scene["simulation"]), "particles": {"mass": a.uniform_mass},
             "forces": scene["forces"]})
        b.add_particles(x0, v0)
        a.step(4)
        b.step(4)
        return np.array_equal(bits(a.positions), bits(b.positions))

    def after_step0(sim):
        x = sim.positions
        sim.step(0)
        x[:] *= 1.2

    def through_plain(sim):
        np.asarray(sim.positions)[:] *= 1.2  # unchecked, but noticed

    assert run(plummer(300, solver="direct"), after_step0)
    assert run(plummer(300, solver="direct"), through_plain)
    # Without rollback the blocks stay put: a view of before a step stays
    # valid, and writes through it after the step count.
    scene = plummer(300, solver="direct", rollback=False)
    sim = partix.Simulation(scene)
    x = sim.positions
    sim.step(1)

    def later(s):
        x[:] *= 1.2

    assert run(scene, later)


def test_reading_views_costs_no_evaluations():
    quiet, reader = partix.Simulation(plummer(500)), partix.Simulation(plummer(500))
    for _ in range(10):
        quiet.step()
        reader.step()
        reader.positions[:, 0].sum()
        reader.velocities.max()
    assert reader.counters()["evaluations"] == quiet.counters()["evaluations"] == 11
    assert np.array_equal(bits(reader.positions), bits(quiet.positions))


def test_masses_written_reach_the_potential():
    sim = partix.Simulation(falling())
    rng = np.random.default_rng(4)
    sim.add_particles(rng.normal(size=(400, 3)), masses=np.full(400, 1.0 / 400))
    sim.add_kernel("gravity", solver="barnes-hut", softening=0.05)
    sim.step(1)
    e0 = sim.diagnostics()["potential"]
    sim.masses[:] *= 2.0
    assert sim.diagnostics()["potential"] == pytest.approx(4.0 * e0, rel=1e-12)


def test_copies_of_views_never_go_stale():
    import copy
    sim = partix.Simulation(plummer(100))
    x = sim.positions
    copies = [x.astype(np.float32), x.flatten(), x.reshape(-1), copy.copy(x), copy.deepcopy(x), x.take([1, 2], axis=0),
              x.repeat(2, axis=0), x[:, 0].copy()]
    a = np.empty(x.shape)
    frac, whole = np.modf(x, out=(a, None))
    assert frac is a and whole is not None and np.array_equal(whole + frac, np.asarray(x))
    sim.step(1)
    for c in copies:
        assert np.all(np.isfinite(c))
    with pytest.raises(partix.StaleViewError):
        x.fill(0.0)
    with pytest.raises(partix.StaleViewError):
        x.sort(axis=0)


def test_dicts_that_contain_themselves_and_bad_particle_keys():
    d = {}
    d["a"] = d
    with pytest.raises(partix.SceneError, match="nested deeper"):
        partix.Simulation({"simulation": d})
    loop = []
    loop.append(loop)
    with pytest.raises(partix.SceneError, match="nested deeper"):
        partix.Simulation({"output": {"times": loop}})
    sim = partix.Simulation({"simulation": {"dt": 0.01}, "particles": {"radius": 0.1}})
    with pytest.raises(ValueError, match="masses="):
        sim.add_particles(np.zeros((1, 3)), mass=[-5.0])
    with pytest.raises(ValueError, match="> 0"):
        sim.add_particles(np.zeros((1, 3)), radii=[-0.1])
    with pytest.raises(ValueError, match="finite"):
        sim.add_particles(np.array([[np.nan, 0.0, 0.0]]), masses=[1.0])
    assert sim.n == 0 and "mass" not in sim.attributes
