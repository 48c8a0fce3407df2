#!/usr/bin/env bash
# The decomposed coupled model (docs/mpi.md "The coupled model") raced against itself:
# bpcm_mpi_model_race (bench/mpi_model_race.cpp) on 1 rank × 1 thread, 1 rank × 2 threads and
# 2 ranks × 1 thread, ROUNDS times in turn, printing each run and the median wall time of each.
# The kinetic energy at the end must be the same in every run (bit for bit on any number of ranks
# and threads); the script stops if it is not.
#
#   bench/mpi_model_race.sh                          # 640 × 40 discs, 1000 steps, 5 rounds
#   COLUMNS=320 ROWS=24 STEPS=600 ROUNDS=3 bench/mpi_model_race.sh
# Environment: BPCM_BUILD_DIR (a configured Release build with bpcm::mpi and the benchmarks;
# default build/release).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
build="$(realpath -m "${BPCM_BUILD_DIR:-$repo/build/release}")"
columns="${COLUMNS:-640}" rows="${ROWS:-40}" steps="${STEPS:-1000}" rounds="${ROUNDS:-5}"
cmake --build "$build" --target bpcm_mpi_model_race -j2 >/dev/null
race="$build/bench/bpcm_mpi_model_race"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
declare -A walls
energy=""
for round in $(seq "$rounds"); do
  for cfg in "1 1" "1 2" "2 1"; do
    set -- $cfg
    out=$(OMP_NUM_THREADS=$2 mpirun -np "$1" --bind-to none -x OMP_NUM_THREADS "$race" "$columns" "$rows" "$steps")
    echo "$out"
    e=$(sed -n 's/.*kinetic_energy=\([^ ]*\).*/\1/p' <<<"$out")
    if [ -z "$energy" ]; then energy=$e; elif [ "$e" != "$energy" ]; then
      echo "mpi_model_race: kinetic energy $e differs from $energy" >&2; exit 1
    fi
    walls[$cfg]+="$(sed -n 's/.*wall=\([^ ]*\) s.*/\1/p' <<<"$out") "
  done
done
median() { tr ' ' '\n' <<<"$1" | sed '/^$/d' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
m11=$(median "${walls[1 1]}") m12=$(median "${walls[1 2]}") m21=$(median "${walls[2 1]}")
echo "median wall: 1 rank x 1 thread $m11 s, 1 rank x 2 threads $m12 s, 2 ranks x 1 thread $m21 s"
awk -v a="$m11" -v b="$m12" -v c="$m21" 'BEGIN {
  printf "speed-up: 2 threads %.3f, 2 ranks %.3f; ratio_2rank (2 ranks / 2 threads) %.3f\n", a / b, a / c, b / c }'
