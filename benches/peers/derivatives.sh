#!/usr/bin/env bash
# Jacobians of the dynamics, flexloop against Pinocchio (not part of CI):
# flexloop's generated Jacobian (`Solver::jacobian` of `Builder::jacobian`:
# unrolled in lane values, or from four-wide directional derivatives)
# against Pinocchio's analytical ABA
# derivatives (`computeABADerivatives`) on the peer chains of 8, 16 and 32
# spherical links, with each library's forward dynamics beside it, in one
# run. Both are built for the baseline x86-64 target (no -march=native),
# the way the workspace's benches are, or with `native` both for this
# machine's CPU (g++ -march=native, rustc -C target-cpu=native, in
# target/peers/target as run.sh's builds).
#
#   [ALTERNATIONS=8] benches/peers/derivatives.sh [ROUNDS] [native]
set -euo pipefail
cd "$(dirname "$0")/../.."
rounds=${1:-31}
source benches/peers/setup.sh

march=()
crit="$(pwd)/target/criterion/chain_jacobian"
if [ "${2:-}" = native ]; then
    march=(-march=native)
    export RUSTFLAGS="-C target-cpu=native" CARGO_TARGET_DIR="$work/target"
    crit="$work/target/criterion/chain_jacobian"
fi

echo "== building the Pinocchio $version derivatives program (g++ -O3 ${march[*]:-})"
g++ -std=c++17 -O3 "${march[@]}" -DNDEBUG -w "${defines[@]}" \
    -I"$prefix/include" -I"$prefix/include/eigen3" \
    benches/peers/pinocchio_derivatives.cpp -o "$work/pinocchio_derivatives"

echo "== building flexloop's stiff bench (the chains' Jacobians) ${RUSTFLAGS:-}"
cargo bench -q -p flexloop-benches --features stiff --bench stiff --no-run

# This VM's speed flips between phases up to 2x apart within minutes: the
# two programs run alternately, ALTERNATIONS times, and each time is the
# fastest of its runs (Pinocchio's a median over ROUNDS rounds per run,
# flexloop's criterion's estimate per run).
alternations=${ALTERNATIONS:-8}
echo "== timing: Pinocchio and flexloop alternately, $alternations times"
for i in $(seq 1 "$alternations"); do
    "$work/pinocchio_derivatives" "$rounds" > "$work/derivatives_pinocchio_$i.txt"
    cargo bench -q -p flexloop-benches --features stiff --bench stiff -- \
        --warm-up-time 0.5 --measurement-time 2 chain_jacobian > /dev/null 2>&1
    for what in derivatives jacobian; do
        for n in 8 16 32; do
            "$work/venv/bin/python" -c 'import json, sys; e = json.load(open(sys.argv[1])); print((e.get("slope") or e["mean"])["point_estimate"])' \
                "$crit/$what/$n/new/estimates.json" > "$work/derivatives_flexloop_${what}_${n}_$i.txt"
        done
    done
done

"$work/venv/bin/python" - "$work" "$alternations" <<'PY'
import sys
work, k = sys.argv[1], int(sys.argv[2])
pin = [dict((int(l.split()[0]), list(map(float, l.split()[1:]))) for l in open(f"{work}/derivatives_pinocchio_{i}.txt")) for i in range(1, k + 1)]
def flex(what, n):
    return min(float(open(f"{work}/derivatives_flexloop_{what}_{n}_{i}.txt").read()) for i in range(1, k + 1))
print("| links | flexloop derivatives | flexloop Jacobian | Pinocchio aba | Pinocchio computeABADerivatives | Jacobian / computeABADerivatives |")
print("|---:|---:|---:|---:|---:|---:|")
for n in (8, 16, 32):
    aba = min(r[n][0] for r in pin)
    der = min(r[n][1] for r in pin)
    fd, fj = flex("derivatives", n), flex("jacobian", n)
    print(f"| {n} | {fd/1e3:.2f} µs | {fj/1e3:.1f} µs | {aba/1e3:.2f} µs | {der/1e3:.1f} µs | {fj/der:.2f} |")
PY
