#!/usr/bin/env bash
# Installs partix into a staging prefix, builds examples/embed against it
# with find_package(partix), and runs it.
set -euo pipefail
build="$1" source="$2" work="$3"
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$source/examples/embed" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/embed"
# The Python package, where the build has it: imported from the staged
# prefix alone (no build tree on the path), a scene stepped.
python="${4:-}"
if [ -n "$python" ]; then
  site=$(echo "$work"/prefix/lib/python3*/dist-packages)
  [ -f "$site/partix/__init__.py" ] || { echo "no partix package under $work/prefix" >&2; exit 1; }
  (cd "$work" && PYTHONPATH="$site" "$python" -c "
import partix
sim = partix.Simulation('$source/scenes/kepler.toml', set=['simulation.steps=10'])
sim.run()
assert sim.step_index == 10, sim.step_index
print('python: partix from', partix.__file__, 'ran', sim.step_index, 'steps')
")
fi
