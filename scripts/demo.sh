#!/usr/bin/env bash
# Runs the flagship example that exists in this build, writing its results under ./out/.
set -euo pipefail
build=${1:-build/release}
mkdir -p out
for candidate in rsa_slope bedding_slope sliding_particle contact_scene; do
  exe=$(find "$build/examples" -type f -name "$candidate" -perm -u+x 2>/dev/null | head -n 1)
  if [ -n "$exe" ]; then
    echo "demo: running $candidate (results in out/$candidate)"
    exec "$exe" --out "out/$candidate"
  fi
done
echo "demo: no example was built" >&2
exit 1
