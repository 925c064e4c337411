#!/usr/bin/env bash
# bench/realtime.sh: one realtime run of a generated tree and its per-agent lags
# (docs/performance.md#realtime-100-uavs-at-100-hz).
#
# Runs `wingman run --clock realtime` on the generated N-UAV binary tree of bench/formation.sh
# (dt = 1 ms, rate 1, PUBLISH_RATE Hz: chunks of 1000 / PUBLISH_RATE steps) and prints, from the
# agents' `done:` lines: the scheduling class every agent logged, the distribution over agents of
# their p99 chunk lag (min, median, p90, max) and how many are under one publish period, the
# five worst agents, the context switches per agent per wall second during the run (voluntary:
# wake-ups; involuntary: preemptions; figures that load does not move much, unlike the lags),
# CPU per agent and of the monitor, and whether the followers converged, against the in-process
# run (SIM=0 skips it). The load average before and after is printed: lags taken on a loaded
# machine are not final.
#
# Usage: bench/realtime.sh [BUILD_DIR]   (default build; DDS domain $DOMAIN, default 99)
# Environment: N (UAVs, default 100), PUBLISH_RATE (default 100), DURATION (sim = wall seconds,
#   default 30), RT (--rt-priority: auto (default), off, or a SCHED_RR priority), REPEAT (runs,
#   default 1), RUN_ARGS="..." (added to `wingman run`), SIM=0, KEEP=1 (keep the logs).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=tree_scenario.sh
source "$root/bench/tree_scenario.sh"
bin=${1:-$root/build}/bin
domain=${DOMAIN:-99}
n=${N:-100}
rate=${PUBLISH_RATE:-100}
duration=${DURATION:-30}
rt=${RT:-auto}
repeat=${REPEAT:-1}
run_args=${RUN_ARGS:-}
tmp=$(mktemp -d)
trap 'if [ "${KEEP:-0}" = 1 ]; then echo "kept $tmp" >&2; else rm -rf "$tmp"; fi' EXIT
for tool in wingman wingman-agent wingman-monitor; do
  [ -x "$bin/$tool" ] || { echo "error: $bin/$tool not found (./build.sh build)" >&2; exit 2; }
done
period=$(echo "1000 / $rate" | bc -l)

"$bin/wingman" topology generate --shape tree --n "$n" -o "$tmp/tree$n.dot"
tree_scenario "tree$n" "tree$n.dot" "1 ms" "$duration s" "10 ms" > "$tmp/tree$n.yaml"
echo "## Realtime: tree$n, $duration s at rate 1, publish rate $rate Hz (period $(printf %.1f "$period") ms), --rt-priority $rt $run_args"
if [ "${SIM:-1}" = 1 ]; then
  "$bin/wingman" sim "$tmp/tree$n.yaml" --out "$tmp/sim" > "$tmp/sim.txt" 2>&1 || true
fi
# When the followers came within the tolerance to stay: min, median, max, count.
after() { awk '$1 ~ /^uav/ && $(NF-1) == "yes" { print $NF }' "$1" | sort -g |
  awk '{ v[NR] = $1 } END { if (NR) print v[1], v[int((NR + 1) / 2)], v[NR], NR; else print "- - - 0" }'; }

for r in $(seq 1 "$repeat"); do
  out=$tmp/run$r
  echo "### run $r of $repeat; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  rc=0
  # shellcheck disable=SC2086
  "$bin/wingman" run "$tmp/tree$n.yaml" --out "$out" --domain "$domain" --plain --clock realtime \
    --publish-rate "$rate" --rt-priority "$rt" $run_args > "$out.txt" 2>&1 || rc=$?
  echo "exit $rc; load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
  [ "$rc" -le 1 ] || { grep -m1 '^error:' "$out.txt" || tail -3 "$out.txt"; continue; }
  echo "scheduling of the agents: $(sed -n 's/.*scheduling: //p' "$out"/logs/*.log | sort | uniq -c |
    sed 's/^ *//' | paste -sd ';' -)"
  # uav p50 p99 voluntary involuntary, per agent
  # (builds before the context switches were logged: "-" for them)
  for f in "$out"/logs/*.log; do
    line=$(grep -m1 'done: ' "$f" || true)
    [ -n "$line" ] || continue
    lags=$(sed -n 's/.*lag p50 \([0-9.]*\) ms, p99 \([0-9.]*\) ms over.*/\1 \2/p' <<< "$line")
    cs=$(sed -n 's/.*context switches \([0-9.]*\) voluntary, \([0-9.]*\) involuntary.*/\1 \2/p' <<< "$line")
    echo "$(basename "$f" .log) $lags ${cs:-- -}"
  done > "$out.lags"
  sort -k3 -g "$out.lags" | awk -v p="$period" '
    { u[NR] = $1; v[NR] = $3; if ($3 < p) under++ }
    END { if (!NR) { print "no done: lines"; exit }
      printf "p99 lag over agents: min %.2f / median %.2f / p90 %.2f / max %.2f ms; under one period (%.1f ms): %d of %d agents\n",
        v[1], v[int((NR + 1) / 2)], v[int(0.9 * (NR - 1)) + 1], v[NR], p, under, NR
      printf "worst agents (p99 ms):"; for (i = NR; i > NR - 5 && i > 0; i--) printf " %s %.2f", u[i], v[i]; print "" }'
  sort -k2 -g "$out.lags" | awk '{ v[NR] = $2 } END { if (NR) printf "p50 lag, median agent: %.2f ms\n", v[int((NR + 1) / 2)] }'
  grep -v ' -$' "$out.lags" | sort -k4 -g | awk '{ v[NR] = $4; s += $4; t += $5 } END { if (NR)
    printf "context switches per agent per second: voluntary median %.1f (mean %.1f), involuntary mean %.1f\n", v[int((NR + 1) / 2)], s / NR, t / NR }'
  awk -F, 'NR > 1 && $1 == "monitor" { mon = $3 + $4; mv = $6; next }
    NR > 1 && $1 == "discovery-server" { next }
    NR > 1 && $1 == "fork-server" { next } NR > 1 { k++; sum += $3 + $4 }
    END { printf "CPU: %.3f s per agent, monitor %.2f s (%s voluntary switches)\n", sum / k, mon, mv }' "$out/processes.csv"
  grep -E "converged:" "$out.txt" || true
  read -r a_min a_med a_max a_n < <(after "$out.txt")
  line="converged after: median $a_med / max $a_max s ($a_n followers)"
  if [ -s "$tmp/sim.txt" ]; then
    read -r s_min s_med s_max s_n < <(after "$tmp/sim.txt")
    line="$line; in process: median $s_med / max $s_max s ($s_n followers)"
  fi
  echo "$line"
done
