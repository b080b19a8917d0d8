#!/bin/sh
# partix and LAMMPS (Debian's `lammps`, when installed) on the same dense
# packing: particle-steps per second of each and their ratio.
#   bench/lammps/run.sh [N] [steps]      (from the repository root, after a build)
set -eu
N=${1:-1000000}
STEPS=${2:-100}
BIN=${BIN:-build/bin}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$BIN/bench_granular" --write-lammps "$dir/packing.data" "$N" > "$dir/packing.txt"
atoms=$(awk '{print $1}' "$dir/packing.txt")
rate() { # steps, seconds -> particle-steps per second
  awk -v n="$atoms" -v s="$1" -v t="$2" 'BEGIN { printf "%.4g", n * s / t }'
}
for t in 1 2; do
  p=$("$BIN/bench_granular" --benchmark_filter="granular/N:$N/threads:$t/" --benchmark_min_time=0.001 2>/dev/null |
      awk '{ for (i = 1; i <= NF; ++i) if ($i ~ /^particle_steps_per_second=/) {
               v = $i; sub(/.*=/, "", v); sub(/\/s$/, "", v); f = 1
               if (v ~ /k$/) f = 1e3; if (v ~ /M$/) f = 1e6; if (v ~ /G$/) f = 1e9
               sub(/[kMG]$/, "", v); printf "%.4g", v * f } }')
  echo "partix  threads $t: $p particle-steps/s"
  eval "partix_$t=$p"
done
if ! command -v lmp > /dev/null 2>&1; then
  echo "LAMMPS (lmp) is not installed: apt-get install lammps for the comparison"
  exit 0
fi
for np in 1 2; do
  if [ "$np" = 1 ]; then runner=""; else runner="mpirun --allow-run-as-root --oversubscribe -np $np"; fi
  (cd "$dir" && $runner lmp -in "$OLDPWD/bench/lammps/in.granular" -var data packing.data -var steps "$STEPS" \
     -log none -echo none -screen lammps.out > /dev/null 2>&1) || { echo "LAMMPS failed"; cat "$dir/lammps.out"; exit 1; }
  loop=$(awk '/^Loop time of/ { print $4 }' "$dir/lammps.out")
  l=$(rate "$STEPS" "$loop")
  echo "LAMMPS  processes $np: $l particle-steps/s ($STEPS steps in ${loop} s)"
  eval "lammps_$np=$l"
done
awk -v p1="$partix_1" -v p2="$partix_2" -v l1="$lammps_1" -v l2="$lammps_2" 'BEGIN {
  printf "ratio partix / LAMMPS: 1 thread / 1 process %.3f, 2 threads / 2 processes %.3f\n", p1 / l1, p2 / l2 }'
