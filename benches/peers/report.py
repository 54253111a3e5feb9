"""The peer benchmark's table: flexloop's criterion medians (the chain
bench's estimates) beside Pinocchio's medians from the runs before and
after it (their mean), and their ratios. Usage: report.py WORK VERSION."""
import json
import os
import sys

work, version = sys.argv[1], sys.argv[2]
runs = []
for name in ("pinocchio_1.txt", "pinocchio_2.txt"):
    with open(os.path.join(work, name)) as f:
        runs.append({int(n): (float(a), float(w), float(d)) for n, a, w, d in (l.split() for l in f if l.strip())})
accuracy = {}
with open(os.path.join(work, "flexloop.txt")) as f:
    for line in f:
        if line.startswith("accuracy chain_"):
            n = int(line.split("chain_")[1].split(":")[0])
            accuracy[n] = line.split(": ", 1)[1].strip()
print(f"\nOne derivatives call, median (Pinocchio {version}: mean of the runs before and after flexloop's)\n")
print("| links | flexloop | Pinocchio aba (LOCAL) | aba (WORLD) | crba + Cholesky + nle | flexloop / aba LOCAL | flexloop / aba WORLD | flexloop / dense |")
print("|---:|---:|---:|---:|---:|---:|---:|---:|")
for n in (8, 16, 32, 64):
    est = os.path.join(work, "target", "criterion", "chains", "generated", str(n), "new", "estimates.json")
    with open(est) as f:
        ours = json.load(f)["median"]["point_estimate"]
    local, world, dense = (sum(r[n][k] for r in runs) / len(runs) for k in range(3))
    print(f"| {n} | {ours:.0f} ns | {local:.0f} ns | {world:.0f} ns | {dense:.0f} ns | {ours / local:.2f} | {ours / world:.2f} | {ours / dense:.2f} |")
print("\nAccuracy at one random state per chain (max |ΔU̇| / max |U̇|):")
for n in sorted(accuracy):
    print(f"  {n} links: {accuracy[n]}")

robots = []
for name in ("pinocchio_robots_1.txt", "pinocchio_robots_2.txt"):
    with open(os.path.join(work, name)) as f:
        robots.append({r: (float(a), float(d)) for r, a, d in (l.split() for l in f if l.strip())})
print(f"\nURDF robots (mechanisms/urdf), one derivatives call at the same state, median\n")
print("| robot | flexloop | Pinocchio aba (LOCAL) | crba + Cholesky + nle | flexloop / aba | flexloop / dense |")
print("|---|---:|---:|---:|---:|---:|")
for robot in ("ur5", "panda"):
    est = os.path.join(work, "target", "criterion", "robots", "generated", robot, "new", "estimates.json")
    with open(est) as f:
        ours = json.load(f)["median"]["point_estimate"]
    aba, dense = (sum(r[robot][k] for r in robots) / len(robots) for k in range(2))
    print(f"| {robot} | {ours:.0f} ns | {aba:.0f} ns | {dense:.0f} ns | {ours / aba:.2f} | {ours / dense:.2f} |")
