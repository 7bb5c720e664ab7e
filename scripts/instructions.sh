#!/usr/bin/env bash
# Instructions per call of the dynamics kernels, counted by cachegrind:
# deterministic, so a change's effect shows even when the machine's speed
# drifts (time on this shared VM has varied 3x within an hour).
# usage: scripts/instructions.sh [ASSEMBLY ...]   (default: puma puma6)
# Needs valgrind (Debian: valgrind).
set -euo pipefail
cd "$(dirname "$0")/.."
assemblies=("$@")
[ ${#assemblies[@]} -gt 0 ] || assemblies=(puma puma6)
cargo build --release --quiet -p mrr-dynamics --example instructions
bin=target/release/examples/instructions
count() { valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null "$bin" "$@" 2>&1 >/dev/null | awk '/I *refs/ { gsub(",", "", $NF); print $NF }'; }
calls=10000
echo "| assembly | kernel | instructions per call |"
echo "|---|---|---|"
for a in "${assemblies[@]}"; do
  for k in crba forward forward_crba rnea sim_step; do
    base=$(count "$k" "$a" 0)
    total=$(count "$k" "$a" "$calls")
    echo "| $a | $k | $(( (total - base) / calls )) |"
  done
done
