#!/usr/bin/env bash
# Communication of the decomposed DEM engine (docs/mpi.md, "Communication cost"): bpcm_chute on
# chute layers of several sizes (examples/chute/layer.py) under mpirun -np P, printing per rank
# and step the messages and bytes sent, the ghosts held and the largest subdomain. Timings are
# not the point (on a 2-core machine P > 2 is oversubscribed); the traffic does not depend on
# the machine.
#
#   bench/mpi_traffic.sh                      # layers "24x18x10 48x36x20 96x72x20", ranks "2 4"
#   LAYERS="48x36x20" RANKS="2 3 4" STEPS=200 bench/mpi_traffic.sh
# Environment: BPCM_BUILD_DIR (a configured Release build with bpcm::mpi; default build/release),
# WORK (scratch folder, default /tmp/bpcm_mpi_traffic).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
build="$(realpath -m "${BPCM_BUILD_DIR:-$repo/build/release}")"
work="$(realpath -m "${WORK:-/tmp/bpcm_mpi_traffic}")"
layers="${LAYERS:-24x18x10 48x36x20 96x72x20}"
ranks="${RANKS:-2 4}"
steps="${STEPS:-200}"
cmake --build "$build" --target bpcm_chute -j2 >/dev/null
chute="$build/examples/chute/bpcm_chute"
mkdir -p "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
printf "%-10s %8s %6s %10s %10s %10s %12s\n" layer particles ranks owned_max ghosts msgs/step bytes/step
for layer in $layers; do
  data="$work/layer_$layer.data"
  [ -f "$data" ] || python3 "$repo/examples/chute/layer.py" "$data" ${layer//x/ }
  for p in $ranks; do
    out=$(mpirun -np "$p" --oversubscribe -x OMP_NUM_THREADS "$chute" --data "$data" --steps "$steps")
    n=$(sed -n 's/.*particles=\([0-9]*\).*/\1/p' <<<"$out")
    field() { sed -n "s/.*$1=\([^ ]*\).*/\1/p" <<<"$out" | tail -1; }
    printf "%-10s %8s %6s %10s %10s %10s %12s\n" "$layer" "$n" "$p" "$(field owned_max)" \
      "$(field ghosts_per_rank)" "$(field messages_per_step)" "$(field bytes_per_step)"
  done
done
