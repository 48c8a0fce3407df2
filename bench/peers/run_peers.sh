#!/usr/bin/env bash
# Side-by-side DEM throughput on the chute problem (bench/peers/chute/, docs/performance.md):
# LAMMPS (1 and 2 MPI ranks), LIGGGHTS (1 rank) and bpcm's linear_spring_dashpot (1 and 2
# threads) on the same settled data file for the same steps, in one run on one machine.
# Checks bpcm's kinetic energy per particle after the run against LAMMPS (within 0.5 %).
#
#   bench/peers/run_peers.sh                  # sizes "s L": 34,020 and 306,180 spheres
#   SIZES=s STEPS=1000 bench/peers/run_peers.sh
#
# Environment: BPCM_BUILD_DIR (a configured Release build to reuse; default build/peers),
# WORK (scratch folder, default /tmp/bpcm_peers; settled data files found there are reused),
# SIZES, STEPS, BPCM_ARGS (extra options of bpcm_chute, e.g. "--sort 10"). bpcm's OpenMP threads
# sleep while they wait (OMP_WAIT_POLICY=passive unless set): on a machine shared with other
# work, spinning threads take the cores from each other at every loop's barrier (2 threads ran
# 4x slower than 1 that way under a load of 3). The last line:
# ratio_1core=<x> ratio_2core=<y> ke_rel_diff=<z> (first size).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
work="${WORK:-/tmp/bpcm_peers}"
sizes="${SIZES:-s L}"
steps="${STEPS:-1000}"
mkdir -p "$work"

# 1. Peers from Debian when missing.
if ! command -v lmp >/dev/null || ! command -v liggghts >/dev/null || ! command -v mpirun >/dev/null; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q lammps liggghts openmpi-bin
fi

# 2. bpcm's runner.
build="$(realpath -m "${BPCM_BUILD_DIR:-$repo/build/peers}")"  # absolute: the runs cd to $work
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" --target bpcm_chute -j2 >/dev/null
chute="$build/examples/chute/bpcm_chute"

# 3. Settled layers (LAMMPS, same inputs as the peers' figures).
cp "$here"/chute/in.* "$work/"
cd "$work"
if [ ! -f settled_s.data ]; then
  echo "settling 34,020 spheres (30,000 steps)..."
  lmp -in in.settle -var tag s -log settle.log -screen none >/dev/null
  lmp -in in.todata -log todata.log -screen none >/dev/null
fi
if [[ " $sizes " == *" L "* ]] && [ ! -f settled_L.data ]; then
  lmp -in in.rep -log rep.log -screen none >/dev/null
fi

loop_time() { awk '/^Loop time of/ {print $4}' "$1" | tail -1; }
rate() { awk -v n="$1" -v s="$2" -v t="$3" 'BEGIN {printf "%.4g", n * s / t}'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.3f", a / b}'; }

summary=""
printf "%-5s %-22s %14s %12s\n" size code "psteps/s" "KE/particle"
for tag in $sizes; do
  n=$(awk '$2 == "atoms" {print $1; exit}' "settled_${tag}.data")
  lmp -in in.benchdata -var tag "$tag" -var nrun "$steps" -log "lammps1_${tag}.log" -screen none >/dev/null
  mpirun --allow-run-as-root -np 2 lmp -in in.benchdata -var tag "$tag" -var nrun "$steps" \
    -log "lammps2_${tag}.log" -screen none >/dev/null
  liggghts -in in.liggghts_bench -var tag "$tag" -var nrun "$steps" -log "liggghts_${tag}.log" \
    -screen none >/dev/null
  # shellcheck disable=SC2086
  OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}" OMP_NUM_THREADS=1 \
    "$chute" --data "settled_${tag}.data" --steps "$steps" ${BPCM_ARGS:-} >"bpcm1_${tag}.log"
  # shellcheck disable=SC2086
  OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}" OMP_NUM_THREADS=2 \
    "$chute" --data "settled_${tag}.data" --steps "$steps" ${BPCM_ARGS:-} >"bpcm2_${tag}.log"

  l1=$(rate "$n" "$steps" "$(loop_time "lammps1_${tag}.log")")
  l2=$(rate "$n" "$steps" "$(loop_time "lammps2_${tag}.log")")
  g1=$(rate "$n" "$steps" "$(loop_time "liggghts_${tag}.log")")
  b1=$(sed -n 's/.*particle_steps_per_s=\([^ ]*\).*/\1/p' "bpcm1_${tag}.log")
  b2=$(sed -n 's/.*particle_steps_per_s=\([^ ]*\).*/\1/p' "bpcm2_${tag}.log")
  ke_l=$(awk -v s="$steps" '$1 == s && NF == 3 {v = $3} END {print v}' "lammps1_${tag}.log")
  ke_g=$(awk -v s="$steps" -v n="$n" '$1 == s && NF == 4 {v = $3 / n} END {print v}' "liggghts_${tag}.log")
  ke_b1=$(sed -n 's/.* ke=\([^ ]*\).*/\1/p' "bpcm1_${tag}.log")
  ke_b2=$(sed -n 's/.* ke=\([^ ]*\).*/\1/p' "bpcm2_${tag}.log")
  printf "%-5s %-22s %14s %12s\n" "$tag" "LAMMPS 1 rank" "$l1" "$ke_l"
  printf "%-5s %-22s %14s %12s\n" "$tag" "LAMMPS 2 ranks" "$l2" "-"
  printf "%-5s %-22s %14s %12s\n" "$tag" "LIGGGHTS 1 rank" "$g1" "$ke_g"
  printf "%-5s %-22s %14s %12s\n" "$tag" "bpcm 1 thread" "$b1" "$ke_b1"
  printf "%-5s %-22s %14s %12s\n" "$tag" "bpcm 2 threads" "$b2" "$ke_b2"
  [ "$ke_b1" = "$ke_b2" ] || echo "WARNING: bpcm 1 and 2 threads differ: $ke_b1 vs $ke_b2"
  r1=$(ratio "$b1" "$l1")
  r2=$(ratio "$b2" "$l2")
  ke=$(awk -v a="$ke_b1" -v b="$ke_l" 'BEGIN {d = (a - b) / b; if (d < 0) d = -d; printf "%.3g", d}')
  echo "size $tag: N=$n bpcm/LAMMPS 1 core $r1, 2 cores $r2; bpcm thread scaling $(ratio "$b2" "$b1");" \
    "LAMMPS rank scaling $(ratio "$l2" "$l1"); bpcm/LIGGGHTS 1 core $(ratio "$b1" "$g1")"
  [ -z "$summary" ] && summary="ratio_1core=$r1 ratio_2core=$r2 ke_rel_diff=$ke"
  [ -z "${ke_fail:-}" ] && awk -v d="$ke" 'BEGIN {exit !(d > 0.005)}' && ke_fail="$tag"
done
echo "$summary"
[ -z "${ke_fail:-}" ] || exit 1
