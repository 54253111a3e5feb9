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
#   benches/peers/derivatives.sh [ROUNDS] [native]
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

echo "== timing: Pinocchio, flexloop, Pinocchio"
"$work/pinocchio_derivatives" "$rounds" > "$work/derivatives_1.txt"
cargo bench -q -p flexloop-benches --features stiff --bench stiff -- \
    --warm-up-time 1 --measurement-time 3 chain_jacobian 2>&1 | tee "$work/derivatives_flexloop.txt" | grep -E "time:"
"$work/pinocchio_derivatives" "$rounds" > "$work/derivatives_2.txt"

"$work/venv/bin/python" - "$work" "$crit" <<'PY'
import json, os, sys
work, crit = sys.argv[1], sys.argv[2]
runs = [dict((int(l.split()[0]), list(map(float, l.split()[1:]))) for l in open(f"{work}/derivatives_{k}.txt")) for k in (1, 2)]
def median(what, n):
    with open(os.path.join(crit, what, str(n), "new", "estimates.json")) as f:
        return json.load(f)["median"]["point_estimate"]
print("| links | flexloop derivatives | flexloop Jacobian | Pinocchio aba | Pinocchio computeABADerivatives | Jacobian / computeABADerivatives |")
print("|---:|---:|---:|---:|---:|---:|")
for n in (8, 16, 32):
    aba = (runs[0][n][0] + runs[1][n][0]) / 2
    der = (runs[0][n][1] + runs[1][n][1]) / 2
    fd, fj = median("derivatives", n), median("jacobian", n)
    print(f"| {n} | {fd/1e3:.2f} µs | {fj/1e3:.1f} µs | {aba/1e3:.2f} µs | {der/1e3:.2f} µs | {fj/der:.1f} |")
PY
