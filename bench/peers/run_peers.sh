#!/usr/bin/env bash
# Side-by-side DEM throughput on the chute problem (bench/peers/chute/, docs/performance.md):
# LAMMPS (1 and 2 MPI ranks), LIGGGHTS (1 rank) and bpcm's linear_spring_dashpot (1 and 2
# threads, and 2 MPI ranks of 1 thread: mpi/distributed_dem.hpp) on the same settled data file
# for the same steps, in one run on one machine.
# Checks bpcm's kinetic energy per particle after the run against LAMMPS (within 0.5 %).
# The 2D sizes run the same comparison on discs (bench/peers/chute2d/: LAMMPS `dimension 2`,
# `fix enforce2d`, periodic in x; bpcm_chute --dim 2).
#
#   bench/peers/run_peers.sh                  # sizes "s L s2 L2"
#   SIZES=s STEPS=1000 bench/peers/run_peers.sh
#   SIZES="s2 L2" bench/peers/run_peers.sh     # 2D only
#
# Sizes: s, L: 34,020 and 306,180 spheres (3D); s2, L2: 34,000 and 306,000 discs (2D).
# Environment: BPCM_BUILD_DIR (a configured Release build to reuse; default build/peers),
# WORK (scratch folder, default /tmp/bpcm_peers; settled data files found there are reused),
# WORK2D (the 2D scratch folder, default $WORK/2d), SIZES, STEPS, BPCM_ARGS (extra options of
# bpcm_chute, e.g. "--sort 10"). bpcm's OpenMP threads
# sleep while they wait (OMP_WAIT_POLICY=passive unless set): on a machine shared with other
# work, spinning threads take the cores from each other at every loop's barrier (2 threads ran
# 4x slower than 1 that way under a load of 3).
# LIGGGHTS 3.8 reads a 2D data file's density as mass per area (LAMMPS 2021: per volume, also in
# 2D), so it gets a copy with density × 2d/3, the same masses.
# Last lines: ratio2d_1core=<x> ratio2d_2core=<y> ratio2d_2rank=<r> ke2d_rel_diff=<z> (first 2D
# size, when one is selected), then ratio_1core=<x> ratio_2core=<y> ratio_2rank=<r>
# ke_rel_diff=<z> (first 3D size, when one is); ratio_2rank is bpcm on 2 ranks over LAMMPS on 2.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
work="$(realpath -m "${WORK:-/tmp/bpcm_peers}")"
work2d="$(realpath -m "${WORK2D:-$work/2d}")"
sizes="${SIZES:-s L s2 L2}"
steps="${STEPS:-1000}"
want() { [[ " $sizes " == *" $1 "* ]]; }
for tag in $sizes; do
  case "$tag" in
    s | L | s2 | L2) ;;
    *) echo "run_peers.sh: unknown size '$tag' in SIZES (s, L: 3D; s2, L2: 2D)" >&2; exit 2 ;;
  esac
done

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

# 3. Settled layers (LAMMPS, same inputs as the peers' figures; 2D: bench/peers/chute2d/).
# settle_layers DIR INPUTS SMALL LARGE MESSAGE [EXTRA]: the small layer by in.settle (plus the
# EXTRA input, which writes the data file) unless DIR has it, the large one by in.rep when asked.
settle_layers() {
  local dir=$1 inputs=$2 small=$3 large=$4 message=$5 extra=${6:-}
  want "$small" || want "$large" || return 0
  mkdir -p "$dir"
  cp "$here/$inputs"/in.* "$dir/"
  cd "$dir"
  if [ ! -f "settled_$small.data" ]; then
    echo "$message"
    lmp -in in.settle -var tag "$small" -log settle.log -screen none >/dev/null
    if [ -n "$extra" ]; then lmp -in "$extra" -log "${extra#in.}.log" -screen none >/dev/null; fi
  fi
  if want "$large" && [ ! -f "settled_$large.data" ]; then
    lmp -in in.rep -log rep.log -screen none >/dev/null
  fi
}
settle_layers "$work" chute s L "settling 34,020 spheres (30,000 steps)..." in.todata
settle_layers "$work2d" chute2d s2 L2 "settling 34,000 discs (30,000 steps)..."

loop_time() { awk '/^Loop time of/ {print $4}' "$1" | tail -1; }
rate() { awk -v n="$1" -v s="$2" -v t="$3" 'BEGIN {printf "%.4g", n * s / t}'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.3f", a / b}'; }
rel_diff() { awk -v a="$1" -v b="$2" 'BEGIN {d = (a - b) / b; if (d < 0) d = -d; printf "%.3g", d}'; }

summary=""
summary2d=""
printf "%-5s %-22s %14s %12s\n" size code "psteps/s" "KE/particle"
for tag in $sizes; do
  if [[ "$tag" == *2 ]]; then
    dim=2
    cd "$work2d"
    # LIGGGHTS 3.8 takes a 2D file's density as mass per area: the same masses need ρ·(4/3)·r.
    liggghts_tag="${tag}_area"
    if [ ! -f "settled_${liggghts_tag}.data" ] || [ "settled_${tag}.data" -nt "settled_${liggghts_tag}.data" ]; then
      awk '/^Atoms/ {a = 1; print; next} /^[A-Z]/ {a = 0}
           a && NF >= 7 {$4 = sprintf("%.10g", $4 * 2.0 * $3 / 3.0)} {print}' \
        "settled_${tag}.data" >"settled_${liggghts_tag}.data"
    fi
  else
    dim=3
    cd "$work"
    liggghts_tag="$tag"
  fi
  n=$(awk '$2 == "atoms" {print $1; exit}' "settled_${tag}.data")
  lmp -in in.benchdata -var tag "$tag" -var nrun "$steps" -log "lammps1_${tag}.log" -screen none >/dev/null
  mpirun --allow-run-as-root -np 2 lmp -in in.benchdata -var tag "$tag" -var nrun "$steps" \
    -log "lammps2_${tag}.log" -screen none >/dev/null
  liggghts -in in.liggghts_bench -var tag "$liggghts_tag" -var nrun "$steps" -log "liggghts_${tag}.log" \
    -screen none >/dev/null
  # shellcheck disable=SC2086
  OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}" OMP_NUM_THREADS=1 \
    "$chute" --data "settled_${tag}.data" --dim "$dim" --steps "$steps" ${BPCM_ARGS:-} >"bpcm1_${tag}.log"
  # shellcheck disable=SC2086
  OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}" OMP_NUM_THREADS=2 \
    "$chute" --data "settled_${tag}.data" --dim "$dim" --steps "$steps" ${BPCM_ARGS:-} >"bpcm2_${tag}.log"
  # shellcheck disable=SC2086
  OMP_NUM_THREADS=1 mpirun --allow-run-as-root -np 2 -x OMP_NUM_THREADS \
    "$chute" --data "settled_${tag}.data" --dim "$dim" --steps "$steps" ${BPCM_ARGS:-} >"bpcm2r_${tag}.log"

  l1=$(rate "$n" "$steps" "$(loop_time "lammps1_${tag}.log")")
  l2=$(rate "$n" "$steps" "$(loop_time "lammps2_${tag}.log")")
  g1=$(rate "$n" "$steps" "$(loop_time "liggghts_${tag}.log")")
  b1=$(sed -n 's/.*particle_steps_per_s=\([^ ]*\).*/\1/p' "bpcm1_${tag}.log")
  b2=$(sed -n 's/.*particle_steps_per_s=\([^ ]*\).*/\1/p' "bpcm2_${tag}.log")
  b2r=$(sed -n 's/.*particle_steps_per_s=\([^ ]*\).*/\1/p' "bpcm2r_${tag}.log")
  # LAMMPS's thermo `ke` (lj units, normalised per atom) is 0.5 Σ m v² / N in 2D as in 3D: the
  # temperature's dof cancel. The 2D input prints it twice, the second from compute ke/atom.
  ke_l=$(awk -v s="$steps" '$1 == s && (NF == 3 || NF == 4) && $2 + 0 > 0 {v = $3} END {print v}' "lammps1_${tag}.log")
  if [ "$dim" = 2 ]; then
    ke_l_atoms=$(awk -v s="$steps" '$1 == s && NF == 4 {v = $4} END {print v}' "lammps1_${tag}.log")
    awk -v a="$ke_l" -v b="$ke_l_atoms" 'BEGIN {d = a - b; if (d < 0) d = -d; exit !(d > 1e-9 * b)}' &&
      echo "WARNING: LAMMPS thermo ke $ke_l differs from sum of ke/atom / N $ke_l_atoms"
  fi
  ke_g=$(awk -v s="$steps" -v n="$n" '$1 == s && NF == 4 {v = $3 / n} END {print v}' "liggghts_${tag}.log")
  ke_b1=$(sed -n 's/.* ke=\([^ ]*\).*/\1/p' "bpcm1_${tag}.log")
  ke_b2=$(sed -n 's/.* ke=\([^ ]*\).*/\1/p' "bpcm2_${tag}.log")
  ke_b2r=$(sed -n 's/.* ke=\([^ ]*\).*/\1/p' "bpcm2r_${tag}.log")
  printf "%-5s %-22s %14s %12s\n" "$tag" "LAMMPS 1 rank" "$l1" "$ke_l"
  printf "%-5s %-22s %14s %12s\n" "$tag" "LAMMPS 2 ranks" "$l2" "-"
  printf "%-5s %-22s %14s %12s\n" "$tag" "LIGGGHTS 1 rank" "$g1" "$ke_g"
  printf "%-5s %-22s %14s %12s\n" "$tag" "bpcm 1 thread" "$b1" "$ke_b1"
  printf "%-5s %-22s %14s %12s\n" "$tag" "bpcm 2 threads" "$b2" "$ke_b2"
  printf "%-5s %-22s %14s %12s\n" "$tag" "bpcm 2 ranks" "$b2r" "$ke_b2r"
  [ "$ke_b1" = "$ke_b2" ] || echo "WARNING: bpcm 1 and 2 threads differ: $ke_b1 vs $ke_b2"
  [ "$ke_b1" = "$ke_b2r" ] || echo "WARNING: bpcm 1 rank and 2 ranks differ: $ke_b1 vs $ke_b2r"
  r1=$(ratio "$b1" "$l1")
  r2=$(ratio "$b2" "$l2")
  r2r=$(ratio "$b2r" "$l2")
  ke=$(rel_diff "$ke_b1" "$ke_l")
  echo "size $tag: N=$n bpcm/LAMMPS 1 core $r1, 2 cores $r2, 2 ranks $r2r;" \
    "bpcm thread scaling $(ratio "$b2" "$b1"), rank scaling $(ratio "$b2r" "$b1");" \
    "LAMMPS rank scaling $(ratio "$l2" "$l1"); bpcm/LIGGGHTS 1 core $(ratio "$b1" "$g1");" \
    "KE vs LAMMPS: bpcm $ke, LIGGGHTS $(rel_diff "$ke_g" "$ke_l")"
  if [ "$dim" = 2 ]; then
    [ -z "$summary2d" ] && summary2d="ratio2d_1core=$r1 ratio2d_2core=$r2 ratio2d_2rank=$r2r ke2d_rel_diff=$ke"
  else
    [ -z "$summary" ] && summary="ratio_1core=$r1 ratio_2core=$r2 ratio_2rank=$r2r ke_rel_diff=$ke"
  fi
  [ -z "${ke_fail:-}" ] && awk -v d="$ke" 'BEGIN {exit !(d > 0.005)}' && ke_fail="$tag"
done
[ -z "$summary2d" ] || echo "$summary2d"
[ -z "$summary" ] || echo "$summary"
[ -z "${ke_fail:-}" ] || { echo "KE of size $ke_fail differs from LAMMPS by more than 0.5 %" >&2; exit 1; }
