"""partix from Python: scenes, steps and NumPy views of the particle store.

    import partix
    sim = partix.Simulation("scenes/plummer.toml")         # a scene file
    sim = partix.Simulation({"simulation": {"dt": 1e-3}})  # or the same tables as a dict
    sim.step(100)                                          # C++ steps, the GIL released
    x = sim.positions                                      # (N, 3) view, no copy

Views: ``sim.positions`` is an (N, 3) array over the store's three component
blocks (x block, y block, z block): row i is particle i, and the strides are
(8, 8 * stride), so nothing is copied and the engine keeps its
structure-of-arrays layout. It is not C-contiguous (np.ascontiguousarray
copies). A view is valid until the store moves its blocks, which every
committed step does (it writes the new state into fresh blocks), as do
adding, removing and reordering particles: using a stale view raises
``StaleViewError``. Take the array again after stepping; it costs nothing.
A stale view never reads freed or reused memory: it keeps its block, which
the store then never writes again, so it reads the values of its time; plain
arrays made from it (``np.asarray``) and its reading methods (``item``,
``tobytes``) are not checked. Writes through valid views are noticed at the
next step (a fingerprint of the viewed blocks), which then re-evaluates the
forces. While a call runs with the GIL released (``step``, ``diagnostics``)
every other call on the same simulation raises RuntimeError.
"""

import numpy as _np

from ._partix import (Error, NonFiniteError, OutputError, SceneError, SolverError, _Simulation, integrators,
                      kernel_types)

__all__ = ["Simulation", "Error", "SceneError", "NonFiniteError", "SolverError", "OutputError", "StaleViewError",
           "ParticleView", "integrators", "kernel_types"]


class StaleViewError(Error):
    """A view used after the store moved the block it looks at."""


def _plain(a):
    if isinstance(a, ParticleView):
        a._check()
        return a.view(_np.ndarray)
    if isinstance(a, (list, tuple)):
        return type(a)(_plain(x) for x in a)
    return a


class ParticleView(_np.ndarray):
    """A NumPy view of one attribute of the store that raises StaleViewError
    once the store has moved that attribute's block (see the module's doc).
    Indexing, assignment, ufuncs and NumPy functions check it; their results
    are plain arrays (slices stay ParticleViews)."""

    def __array_finalize__(self, obj):
        # Views of a view keep its lease; copies (astype, flatten, take...)
        # own their data and can never go stale.
        self._lease = None if self.flags.owndata else getattr(obj, "_lease", None)

    def _check(self):
        lease = self._lease
        if lease is not None and not lease.valid:
            raise StaleViewError(lease.why())

    def __getitem__(self, key):
        self._check()
        out = super().__getitem__(key)
        if isinstance(out, ParticleView) and not _np.may_share_memory(out, self):
            # A copy (fancy or boolean indexing): it cannot go stale, and
            # must not keep the block alive.
            out._lease = None
            out = out.view(_np.ndarray)
        return out

    def __setitem__(self, key, value):
        self._check()
        super().__setitem__(key, _plain(value))

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        inputs = _plain(inputs)
        out = kwargs.get("out")
        if out is not None:
            kwargs["out"] = _plain(out)
        if "where" in kwargs:
            kwargs["where"] = _plain(kwargs["where"])
        result = getattr(ufunc, method)(*inputs, **kwargs)
        if out is None:
            return result
        # In place (x += 1): hand back the caller's own arrays where given,
        # the computed ones where not (np.modf(x, out=(a, None))).
        if not isinstance(result, tuple):
            return out[0] if out[0] is not None else result
        return tuple(o if o is not None else r for o, r in zip(out, result))

    def __array_function__(self, func, types, args, kwargs):
        args = _plain(args)
        kwargs = {k: _plain(v) for k, v in kwargs.items()}
        return func(*args, **kwargs)

    def __array__(self, dtype=None, *args, **kwargs):
        self._check()
        a = self.view(_np.ndarray)
        return a if dtype is None else a.astype(dtype, copy=False)

    def __repr__(self):
        self._check()
        return "ParticleView(" + repr(self.view(_np.ndarray))[6:]

    def __str__(self):
        self._check()
        return str(self.view(_np.ndarray))

    def __iter__(self):
        self._check()
        return iter(self.view(_np.ndarray))

    def __len__(self):
        self._check()
        return super().__len__()

    # The methods that write in place check too (reading methods such as
    # item() or tobytes() do not: a stale view reads the values of its time).
    def fill(self, value):
        self._check()
        super().fill(value)

    def sort(self, *args, **kwargs):
        self._check()
        super().sort(*args, **kwargs)

    def partition(self, *args, **kwargs):
        self._check()
        super().partition(*args, **kwargs)

    def put(self, *args, **kwargs):
        self._check()
        super().put(*args, **kwargs)

    def itemset(self, *args):
        self._check()
        super().itemset(*args)

    def tolist(self):
        self._check()
        return self.view(_np.ndarray).tolist()

    def copy(self, order="C"):
        self._check()
        return self.view(_np.ndarray).copy(order)

    def __reduce__(self):
        # Pickling a view pickles its values, as a plain array.
        self._check()
        return self.copy().__reduce__()


class Simulation(_Simulation):
    """A scene and the system built from it.

    ``Simulation(path, set=(), threads=0)`` loads a scene file (``set`` as the
    CLI's --set: "section.key=value" strings). ``Simulation(dict)`` or
    ``Simulation(**tables)`` builds one from the scene file's tables as Python
    values: the same keys, validated with the same messages (which name the
    key, e.g. "scene dict: key 'simulation.dt': ..."). ``threads`` > 0 overrides
    the scene's [simulation] threads. Errors are partix.SceneError.
    """

    def __init__(self, scene=None, *, set=(), threads=0, **tables):
        if isinstance(scene, (str, bytes)) or hasattr(scene, "__fspath__"):
            if tables:
                raise TypeError("Simulation(path) takes no scene tables; use set=['section.key=value', ...]")
            import os
            super().__init__(os.fsdecode(scene), list(set), int(threads))
            return
        if scene is None:
            scene = {}
        elif not isinstance(scene, dict):
            raise TypeError("Simulation: expected a scene file's path or a dict, not " + type(scene).__name__)
        if set:
            raise TypeError("set= applies to scene files; change the dict instead")
        merged = dict(scene)
        merged.update(tables)
        super().__init__(merged, int(threads))

    def __repr__(self):
        return (f"<partix.Simulation {self.name!r}: N = {self.n}, step {self.step_index}, t = {self.time:g}, "
                f"kernels {self.kernels}>")

    # Views of the store, fresh at each access (no copy).
    def array(self, name):
        """A view of attribute `name` ("position", "velocity", "mass", "radius",
        "charge", a kernel's own attribute, ...): (N, 3) for vectors, (N,)
        otherwise. Id and acceleration are read-only (the engine writes
        them); writes to the others are the state the next step starts from."""
        raw = self._view(name)
        view = raw.view(ParticleView)
        view._lease = raw.base
        return view

    @property
    def positions(self):
        return self.array("position")

    @property
    def velocities(self):
        return self.array("velocity")

    @property
    def accelerations(self):
        """The accelerations of the last evaluated state (read-only)."""
        return self.array("acceleration")

    @property
    def masses(self):
        """A view of the mass array; scenes of one mass have none
        (sim.uniform_mass) and raise partix.Error."""
        return self.array("mass")

    @property
    def ids(self):
        return self.array("id")

    def add_particles(self, positions, velocities=None, masses=None, radii=None, pinned=None, **attributes):
        """Appends particles from arrays: positions and velocities (N, 3),
        masses, radii, pinned and other scalar attributes by name (N,). A
        scene of one uniform mass gets a mass array when masses are given
        (the particles so far keep the uniform mass). Returns the index of
        the first; views taken before are stale."""
        return self._add_particles(positions, velocities, masses, radii, pinned, attributes)

    def add_kernel(self, type, **keys):
        """Adds a built-in force kernel, as a [[forces]] table of the scene
        file: sim.add_kernel("uniform", g=[0, 0, -9.81]) (partix.kernel_types()
        lists them). Checks of the whole scene count the particles the scene
        places, not those added from Python."""
        table = {"type": type}
        table.update(keys)
        self._add_kernel(table)

    def add_force(self, function, *, accelerations=False, name="python"):
        """Adds a force written in Python: function(t, x, v) with x, v (N, 3)
        copies of the state being evaluated, returning (N, 3) forces (divided
        by each particle's mass), or accelerations with accelerations=True.
        The slow path: one call per derivative evaluation, under the GIL, with
        copies in and out; use it for what the engine lacks. The simulation
        holds the function where Python's garbage collector cannot see it: a
        function that refers to its own simulation keeps both alive."""
        self._add_callback(function, bool(accelerations), str(name))
