#!/usr/bin/env bash
# The peer benchmark (README.md here): flexloop's generated `derivatives`
# against Pinocchio's `aba` on rigid chains of 8, 16, 32 and 64 spherical
# links and on the URDF robots of mechanisms/urdf (UR5, Panda), measured
# side by side in one run. Not part of CI.
#
#   benches/peers/run.sh [ROUNDS]
#
# Installs Pinocchio (`pin`) and Eigen (`cmeel-eigen`) from PyPI into a
# virtual environment under target/peers, builds the C++ timing program with
# -O3 -march=native, builds flexloop's chain bench with -C target-cpu=native
# (its own target directory, so the workspace's builds are left alone), then
# times Pinocchio, flexloop (criterion) and Pinocchio again, and prints the
# ratio table and the accuracy of both against flexloop's dense reference.
set -euo pipefail
cd "$(dirname "$0")/../.."
rounds=${1:-31}
source benches/peers/setup.sh

echo "== building the Pinocchio $version timing program (g++ -O3 -march=native)"
# PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION is left undefined, so `aba` is
# compiled here, with -march=native, and not taken from the library.
cxx=(g++ -std=c++17 -O3 -march=native -DNDEBUG -w "${defines[@]}"
    -I"$prefix/include" -I"$prefix/include/eigen3")
"${cxx[@]}" benches/peers/pinocchio_chain.cpp -o "$work/pinocchio_chain"

echo "== building the Pinocchio URDF timing program"
"${cxx[@]}" benches/peers/pinocchio_urdf.cpp -o "$work/pinocchio_urdf"
# Pinocchio's model of each robot, by its URDF parser, with the state.
robots=()
for robot in ur5 panda; do
    "$work/venv/bin/python" benches/peers/urdf_model.py "mechanisms/urdf/$robot.urdf" "$robot" \
        mechanisms/urdf/pinocchio_aba.json > "$work/$robot.model"
    robots+=("$robot" "$work/$robot.model")
done

echo "== building flexloop's chain bench (-C target-cpu=native)"
export CARGO_TARGET_DIR="$work/target"
RUSTFLAGS="-C target-cpu=native" cargo bench -q -p flexloop-benches --bench chains --bench robots --no-run

echo "== timing: Pinocchio, flexloop, Pinocchio"
"$work/pinocchio_chain" "$rounds" "$work/states.txt" > "$work/pinocchio_1.txt"
FLEXLOOP_PINOCCHIO_STATES="$work/states.txt" RUSTFLAGS="-C target-cpu=native" \
    cargo bench -q -p flexloop-benches --bench chains -- --warm-up-time 1 --measurement-time 3 \
    2>&1 | tee "$work/flexloop.txt" | grep -E "accuracy|time:"
"$work/pinocchio_chain" "$rounds" "$work/states_2.txt" > "$work/pinocchio_2.txt"
"$work/pinocchio_urdf" "$rounds" "${robots[@]}" > "$work/pinocchio_robots_1.txt"
RUSTFLAGS="-C target-cpu=native" cargo bench -q -p flexloop-benches --bench robots -- \
    --warm-up-time 1 --measurement-time 3 2>&1 | grep -E "time:"
"$work/pinocchio_urdf" "$rounds" "${robots[@]}" > "$work/pinocchio_robots_2.txt"

"$work/venv/bin/python" benches/peers/report.py "$work" "$version"
