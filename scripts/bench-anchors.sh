#!/usr/bin/env bash
# mrr's kernels beside pinocchio's (C++, -O3 -march=native), measured back
# to back on the same URDF and joint values, and the ratio mrr / pinocchio.
# usage: scripts/bench-anchors.sh [ASSEMBLY ...]   (default: puma6 puma)
#        ROUNDS=N (default 3): rounds of pinocchio then mrr; each figure is
#        the fastest of its rounds, since a shared machine only ever adds
#        time (pinocchio's: the median of 15 batches of 200,000 calls;
#        mrr's: criterion's median over 3 s).
#
# Not part of .ci/run: it takes a few minutes, and its first run needs the
# network for pinocchio's venv (PyPI) and g++/Eigen (Debian); see
# scripts/pin/pin-bench.sh. Run it on a quiet machine.
set -euo pipefail
cd "$(dirname "$0")/.."
assemblies=("$@")
[ ${#assemblies[@]} -gt 0 ] || assemblies=(puma6 puma)
rounds=${ROUNDS:-3}
cargo build --release --quiet
quick=(--warm-up-time 1 --measurement-time 3 --noplot)
median() { python3 -c "import json,sys; print('%.1f' % json.load(open(sys.argv[1]))['median']['point_estimate'])" "target/criterion/${1//\//_}/new/estimates.json"; }
kernels=("fk tool_fk" "jacobian jacobian" "rnea rnea" "crba crba" "aba forward_dynamics")
echo "$(date -u +%F), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $rounds rounds"
echo
echo "| assembly | kernel | pinocchio (ns) | mrr (ns) | mrr / pinocchio |"
echo "|---|---|---|---|---|"
for a in "${assemblies[@]}"; do
  n=$(target/release/mrr dh --assembly "$a" --format json | python3 -c "import json,sys; print(len(json.load(sys.stdin)['rows']))")
  # The benches cover puma (3 joints) and puma6 (6), labelled by their joints.
  label="${n}dof"
  declare -A pin=() ours=()
  for ((r = 1; r <= rounds; r++)); do
    out=$(scripts/pin/pin-bench.sh target/release/mrr "$a")
    cargo bench --quiet -p mrr-kinematics --bench kinematics -- "^(tool_fk|jacobian)/$label\$" "${quick[@]}" >/dev/null 2>&1
    cargo bench --quiet -p mrr-dynamics --bench dynamics -- "^(rnea|crba|forward_dynamics)/$label\$" "${quick[@]}" >/dev/null 2>&1
    for k in "${kernels[@]}"; do
      set -- $k
      p=$(echo "$out" | awk -v k="$1" '$1 == k { print $2 }')
      m=$(median "$2/$label")
      pin[$1]=$(python3 -c "import sys; a=sys.argv[1]; print(min(float(a), float(sys.argv[2])) if a else sys.argv[2])" "${pin[$1]:-}" "$p")
      ours[$1]=$(python3 -c "import sys; a=sys.argv[1]; print(min(float(a), float(sys.argv[2])) if a else sys.argv[2])" "${ours[$1]:-}" "$m")
    done
  done
  for k in "${kernels[@]}"; do
    set -- $k
    r=$(python3 -c "import sys; print('%.2f' % (float(sys.argv[1]) / float(sys.argv[2])))" "${ours[$1]}" "${pin[$1]}")
    name=$1; [ "$1" = aba ] && name="forward dynamics (ABA)"
    echo "| $a | $name | ${pin[$1]} | ${ours[$1]} | $r |"
  done
  unset pin ours
done
