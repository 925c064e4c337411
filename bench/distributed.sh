#!/usr/bin/env bash
# Distributed vs in-process: the paper pair and the 15-UAV tree, 60 s at dt = 1 ms, lockstep,
# as `wingman sim` and as `wingman run`. Prints wall time (start-up included), time to first
# step (process start, discovery and the START barrier: the monitor's "ready after"), sim
# seconds per wall second, and the distributed/in-process ratio; checks the trajectories are
# byte-identical.
# Usage: bench/distributed.sh [BUILD_DIR]      (default build; DDS domain 60; bc needed)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build}/bin
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# 60-second variants of the scenarios (tree15.yaml itself runs 120 s).
for s in paper tree15; do
  sed -e "s#topology: ../topology/#topology: $root/topology/#" \
      -e "s/duration: [0-9]* s/duration: 60 s/" "$root/scenarios/$s.yaml" > "$tmp/$s.yaml"
done

now() { date +%s.%N; }
printf '%-8s %-9s %9s %14s %14s %8s  %s\n' case mode "wall [s]" "first step [s]" "sim s/wall s" ratio trajectory
for s in paper tree15; do
  # exit code 1 (not converged within 60 s) is fine here; 2 is not
  t0=$(now); "$bin/wingman" sim "$tmp/$s.yaml" --out "$tmp/$s-sim" > "$tmp/$s-sim.txt" || [ $? -eq 1 ]; t1=$(now)
  wall_sim=$(echo "$t1 - $t0" | bc -l)
  printf '%-8s %-9s %9.3f %14s %14.1f %8s  %s\n' "$s" sim "$wall_sim" "-" \
    "$(echo "60 / $wall_sim" | bc -l)" "1" "reference"
  t0=$(now); "$bin/wingman" run "$tmp/$s.yaml" --out "$tmp/$s-run" --domain 60 --plain > "$tmp/$s-run.txt" || [ $? -eq 1 ]; t1=$(now)
  wall_run=$(echo "$t1 - $t0" | bc -l)
  first=$(sed -n 's/.*ready after \([0-9.e-]*\) s.*/\1/p' "$tmp/$s-run.txt")
  same=$(cmp -s "$tmp/$s-sim/trajectory.csv" "$tmp/$s-run/trajectory.csv" && echo identical || echo DIFFERENT)
  printf '%-8s %-9s %9.3f %14.3f %14.1f %8.1f  %s\n' "$s" run "$wall_run" "$first" \
    "$(echo "60 / $wall_run" | bc -l)" "$(echo "$wall_run / $wall_sim" | bc -l)" "$same"
done
