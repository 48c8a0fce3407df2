#!/usr/bin/env bash
# A landslide example raced against itself on 1 rank × 1 thread, 1 rank × 2 threads and
# 2 ranks × 1 thread (docs/mpi.md "Observers, and the landslide examples under mpirun"), ROUNDS
# times in turn, printing each run's throughput line and settling time and the median stepping
# wall time of each. The closing line must be the same in every run (one rank's results, bit
# for bit, on any number of ranks and threads); the script stops if it is not.
#
#   bench/landslide_ranks_race.sh                                # rsa_slope --scale paper --time 1
#   PROGRAM=bedding_slope ARGS="--scale small --time 6" ROUNDS=5 bench/landslide_ranks_race.sh
# Environment: BPCM_BUILD_DIR (a configured Release build with bpcm::mpi; default build/release),
# PROGRAM (rsa_slope, bedding_slope), ARGS, ROUNDS (3).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
build="$(realpath -m "${BPCM_BUILD_DIR:-$repo/build/release}")"
program="${PROGRAM:-rsa_slope}" args="${ARGS:---scale paper --time 1}" rounds="${ROUNDS:-3}"
cmake --build "$build" --target "$program" -j2 >/dev/null
exe="$(find "$build/examples" -type f -name "$program" -perm -u+x | head -n 1)"
out_dir="$(mktemp -d)"
trap 'rm -rf "$out_dir"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
declare -A walls
closing=""
for round in $(seq "$rounds"); do
  for cfg in "1 1" "1 2" "2 1"; do
    set -- $cfg
    # shellcheck disable=SC2086 # ARGS is a list of options
    out=$(OMP_NUM_THREADS=$2 mpirun -np "$1" --bind-to none -x OMP_NUM_THREADS "$exe" $args \
      --threads "$2" --frames 1 --no-plots --out "$out_dir/run" | tr '\r' '\n')
    line=$(grep -a '^steps=' <<<"$out")
    settling=$(grep -a -o '([0-9.]* s wall)' <<<"$out" | tail -n 1 || true)
    echo "ranks=$1 threads=$2 load=$(cut -d' ' -f1 /proc/loadavg) settling $settling: $line"
    last=$(tail -n 1 <<<"$out")
    if [ -z "$closing" ]; then closing=$last; elif [ "$last" != "$closing" ]; then
      echo "landslide_ranks_race: '$last' differs from '$closing'" >&2; exit 1
    fi
    walls[$cfg]+="$(sed -n 's/.* wall=\([^ ]*\) s.*/\1/p' <<<"$line") "
  done
done
echo "closing line of every run: $closing"
median() { tr ' ' '\n' <<<"$1" | sed '/^$/d' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
m11=$(median "${walls[1 1]}") m12=$(median "${walls[1 2]}") m21=$(median "${walls[2 1]}")
echo "median stepping wall: 1 rank x 1 thread $m11 s, 1 rank x 2 threads $m12 s, 2 ranks x 1 thread $m21 s"
awk -v a="$m11" -v b="$m12" -v c="$m21" 'BEGIN {
  printf "speed-up: 2 threads %.3f, 2 ranks %.3f\n", a / b, a / c }'
