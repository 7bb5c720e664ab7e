#!/usr/bin/env bash
# mrr's kernels beside pinocchio's (C++, -O3 -march=native), measured back
# to back on the same URDF and joint values, and the ratio mrr / pinocchio.
# usage: scripts/bench-anchors.sh [ASSEMBLY ...]   (default: puma6 puma)
#        ROUNDS=N (default 6): rounds of pinocchio's timer then mrr's
#        (crates/dynamics/examples/pin_timer.rs), each the median of 15
#        batches of 200,000 calls, so the two run seconds apart; each
#        figure is the fastest of its rounds, since a shared machine only
#        ever adds time.
#        NATIVE=1 (the default) builds mrr's timer with
#        `-C target-cpu=native -C llvm-args=-fp-contract=fast`, as
#        pinocchio's is built with g++ `-O3 -march=native`, in target/native
#        (the first run builds it, a few minutes). g++ fuses a product and a
#        sum into one FMA by default (-ffp-contract=fast outside ISO C;
#        pinocchio's timer holds thousands of FMA instructions); rustc never
#        does unless told, so the flag gives both sides the same licence.
#        NATIVE=0 times the portable default build (x86-64 baseline: SSE2,
#        no FMA).
#
# Not part of .ci/run: it takes a few minutes, and its first run needs the
# network for pinocchio's venv (PyPI) and g++/Eigen (Debian); see
# scripts/pin/pin-bench.sh. Run it on a quiet machine.
set -euo pipefail
cd "$(dirname "$0")/.."
assemblies=("$@")
[ ${#assemblies[@]} -gt 0 ] || assemblies=(puma6 puma)
rounds=${ROUNDS:-6}
cargo build --release --quiet
mrr=$PWD/target/release/mrr
if [ "${NATIVE:-1}" = 1 ]; then
  export RUSTFLAGS="-C target-cpu=native -C llvm-args=-fp-contract=fast" CARGO_TARGET_DIR=$PWD/target/native
  build="mrr: -C target-cpu=native -C llvm-args=-fp-contract=fast"
else
  build="mrr: the default target"
fi
cargo build --release --quiet -p mrr-dynamics --example pin_timer
timer=${CARGO_TARGET_DIR:-target}/release/examples/pin_timer
kernels=(fk jacobian rnea crba aba)
declare -A sim=()
min() { python3 -c "import sys; print(min(float(x) for x in sys.argv[1:]))" "$@"; }
echo "$(date -u +%F), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $rounds rounds, $build, pinocchio: -O3 -march=native"
echo
echo "| assembly | kernel | pinocchio (ns) | mrr (ns) | mrr / pinocchio |"
echo "|---|---|---|---|---|"
for a in "${assemblies[@]}"; do
  declare -A pin=() ours=()
  for ((r = 1; r <= rounds; r++)); do
    p=$(scripts/pin/pin-bench.sh "$mrr" "$a")
    m=$("$timer" "$a")
    for k in "${kernels[@]}"; do
      pin[$k]="${pin[$k]:-} $(echo "$p" | awk -v k="$k" '$1 == k { print $2 }')"
      ours[$k]="${ours[$k]:-} $(echo "$m" | awk -v k="$k" '$1 == k { print $2 }')"
    done
    sim[$a]="${sim[$a]:-} $(echo "$m" | awk '$1 == "sim_step" { print $2 }')"
  done
  for k in "${kernels[@]}"; do
    pk=$(min ${pin[$k]}); mk=$(min ${ours[$k]})
    r=$(python3 -c "import sys; print('%.2f' % (float(sys.argv[1]) / float(sys.argv[2])))" "$mk" "$pk")
    name=$k
    case $k in
      fk) name="tool FK" ;; jacobian) name="Jacobian" ;; rnea) name="RNEA" ;;
      crba) name="CRBA" ;; aba) name="forward dynamics (ABA)" ;;
    esac
    echo "| $a | $name | $pk | $mk | $r |"
  done
  unset pin ours
done
echo
echo "The flexible-joint simulator, one RK4 step at 10 kHz (100 us of plant time; mrr alone):"
echo
echo "| assembly | step (ns) | real-time factor |"
echo "|---|---|---|"
for a in "${assemblies[@]}"; do
  s=$(min ${sim[$a]})
  echo "| $a | $s | $(python3 -c "import sys; print('%.0fx' % (1e5 / float(sys.argv[1])))" "$s") |"
done
