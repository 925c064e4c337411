#!/usr/bin/env bash
# bench/links.sh: the v7 formation across three network namespaces ("hosts"), every packet
# between them through wingman_linkem (tests/linkem.cpp: one-way delay and per-packet loss over
# TUN devices, in place of tc netem, which this kernel lacks), against the same namespaces with
# a clean link (delay 0, loss 0, same relay). Prints, per follower, the convergence time and
# the final tracking error of a realtime run (100 Hz publishing, rate 1), then the time of a
# lockstep run through the impaired link and whether its trajectory.csv is byte-identical to
# `wingman sim`'s.
#
# Placement as in tests/hosts_test.cpp: the monitor in namespace 0, UAV k of (lead, left1, left2,
# left3, right1, right2, right3) in namespace k % 3, so every leader-follower edge crosses the
# link. Static discovery (a host map), UDP only.
#
# Usage: bench/links.sh [BUILD_DIR]   (root: ip netns, TUN)
# Environment: DELAY_MS (default 20), LOSS (default 0.05), DURATION (realtime, default 60 s),
#   BATCH (lockstep steps per message, default 0: the agents' default), DOMAIN (65).
# The lockstep grid over delay and loss: bench/lockstep_links.sh.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build}/bin
delay=${DELAY_MS:-20}
loss=${LOSS:-0.05}
duration=${DURATION:-60}
batch=${BATCH:-0}
domain=${DOMAIN:-65}
for b in wingman wingman-agent wingman-monitor wingman_linkem; do
  [ -x "$bin/$b" ] || { echo "bench/links.sh: $bin/$b missing (./build.sh build)" >&2; exit 2; }
done
# shellcheck source=three_hosts.sh
source "$root/bench/three_hosts.sh"
tmp=$(mktemp -d)
three_hosts lk 10.165.0
pids=()
cleanup() {
  three_hosts_down
  rm -rf "$tmp"
}
trap cleanup EXIT
three_hosts_up
now() { date +%s.%N; }

# run LABEL DELAY LOSS CLOCK SCENARIO EXTRA... : one formation through a fresh relay
run() {
  local label=$1 d=$2 l=$3 clock=$4 scenario=$5; shift 5
  start_relay "$tmp/$label-linkem.txt" "$d" "$l" 7
  local common=(--scenario "$scenario" --domain "$domain" --run "links-$label-$$" --clock "$clock"
                --transport udp --discovery static --hosts "$hosts" --start-timeout 60 --stall-timeout 60 "$@")
  local t0
  t0=$(now)
  fly_formation "$tmp/$label" "${common[@]}"
  elapsed=$(echo "$(now) - $t0" | bc)
  kill -TERM "$relay"; wait "$relay" || true
  relay_line=$(grep 'linkem: forwarded' "$tmp/$label-linkem.txt" || echo '?')
  echo "$label: monitor exit $rc, $(printf '%.1f' "$elapsed") s wall; ${relay_line#linkem: }"
  grep -m1 -E '^converged:|^error' "$tmp/$label-monitor.txt" || true
}

# per follower: converge_time and final_error_norm from summary.json (one field per line)
table() {
  awk '/"id":/ { gsub(/[",]/, "", $2); id = $2 }
       /"final_error_norm":/ { gsub(/,/, "", $2); err[id] = $2 }
       /"converge_time":/ { gsub(/,/, "", $2); t[id] = $2; if (id != "lead") order[++n] = id }
       END { for (i = 1; i <= n; i++) printf "%s %s %s\n", order[i], t[order[i]], err[order[i]] }' "$1"
}

sed -e "s/duration: [0-9]* s/duration: $duration s/" -e "s#topology: ../topology/#topology: $root/topology/#" \
  "$root/scenarios/v7.yaml" > "$tmp/v7.yaml"
echo "## v7 across 3 namespaces, realtime (rate 1, 100 Hz publishing), $duration s"
run clean 0 0 realtime "$tmp/v7.yaml" --rate 1 --publish-rate 100
run impaired "$delay" "$loss" realtime "$tmp/v7.yaml" --rate 1 --publish-rate 100
echo
printf '%-8s %14s %14s %16s %16s\n' follower "clean t_c [s]" "impaired t_c" "clean |e| end" "impaired |e| end"
join <(table "$tmp/clean/summary.json" | sort) <(table "$tmp/impaired/summary.json" | sort) |
  awk '{ printf "%-8s %14s %14s %16s %16s\n", $1, $2, $4, $3, $5 }'
echo "(t_c: converge_time of summary.json, when the follower last entered its tolerance for good;"
echo " null: not within tolerance at the end; |e|: final_error_norm against its leader)"

echo
echo "## v7 lockstep ($(grep -o 'duration: [0-9]* s' "$root/scenarios/v7.yaml")) through delay $delay ms, loss $loss, --batch $batch (0: default)"
"$bin/wingman" sim "$root/scenarios/v7.yaml" --out "$tmp/sim" > /dev/null || [ $? -eq 1 ]
run lockstep-clean 0 0 lockstep "$root/scenarios/v7.yaml" --batch "$batch"
run lockstep "$delay" "$loss" lockstep "$root/scenarios/v7.yaml" --batch "$batch"
for l in lockstep-clean lockstep; do
  echo "$l: trajectory $(cmp -s "$tmp/sim/trajectory.csv" "$tmp/$l/trajectory.csv" && echo byte-identical to sim || echo DIFFERENT)"
done
