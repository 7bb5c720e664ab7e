#!/usr/bin/env bash
# Instructions per call of the dynamics kernels, counted by cachegrind:
# deterministic, so a change's effect shows even when the machine's speed
# drifts (time on this shared VM has varied 3x within an hour).
# usage: scripts/instructions.sh [ASSEMBLY ...]   (default: puma puma6)
#        CPU=x86-64-v3 counts a build for that CPU level with FMA
#        contraction (`-C target-cpu=CPU -C llvm-args=-fp-contract=fast`,
#        in target/CPU), the nearest to scripts/bench-anchors.sh's native
#        build that valgrind runs (it has no AVX-512); default: the
#        portable build.
#        KERNELS="crba rnea" counts only those (default: all six).
# Needs valgrind (Debian: valgrind).
set -euo pipefail
cd "$(dirname "$0")/.."
assemblies=("$@")
[ ${#assemblies[@]} -gt 0 ] || assemblies=(puma puma6)
if [ -n "${CPU:-}" ]; then
  export RUSTFLAGS="-C target-cpu=$CPU -C llvm-args=-fp-contract=fast" CARGO_TARGET_DIR=$PWD/target/$CPU
fi
cargo build --release --quiet -p mrr-dynamics --example instructions
bin=${CARGO_TARGET_DIR:-target}/release/examples/instructions
# A run valgrind cannot finish (it lacks some encodings that a -C
# target-cpu build may emit, and says "Illegal opcode") is an error, never
# a count.
count() {
  local log
  if ! log=$(valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null "$bin" "$@" 2>&1 >/dev/null); then
    echo "instructions.sh: valgrind did not finish \`$bin $*\`:" >&2
    echo "$log" | grep -E "Illegal opcode|Process terminating|^[^=-]" | head -5 >&2
    exit 1
  fi
  echo "$log" | awk '/I *refs/ { gsub(",", "", $NF); print $NF }'
}
calls=10000
echo "| assembly | kernel | instructions per call |"
echo "|---|---|---|"
for a in "${assemblies[@]}"; do
  for k in ${KERNELS:-crba forward forward_crba rnea gravity sim_step}; do
    base=$(count "$k" "$a" 0)
    total=$(count "$k" "$a" "$calls")
    echo "| $a | $k | $(( (total - base) / calls )) |"
  done
done
