#!/usr/bin/env bash
# bench/formation.sh: every distributed figure of docs/performance.md in one run.
#
#  1. the floor: Fast DDS one-way latency and throughput between two processes for wingman's
#     sample type, on wingman's own DDS layer (wingman_dds_floor), shared memory and UDP, and
#     what this machine's kernel charges for a page fault and a wake-up (wingman_vm_costs);
#  2. `wingman sim` and `wingman run` (lockstep, 60 s at dt = 1 ms) on the paper pair, the 15-UAV
#     tree of scenarios/ and generated 50-, 100- and 200-UAV binary trees (`wingman topology generate`
#     plus a templated scenario whose "*" entry stands for every follower): wall time (start-up
#     included), time to first step (the monitor's "ready after": process start, discovery, START
#     barrier), steady-state sim seconds per wall second (after START), CPU time and peak memory
#     per agent and of the monitor (the launcher's processes.csv, from wait4), distributed /
#     in-process ratio, and whether trajectory.csv is byte-identical to the simulator's; then
#     the CPU per agent against N (least squares over the trees: the slope is what grows with N);
#     the memory of the agents while they run: the largest sum, sampled every 2 s from
#     /proc/PID/smaps_rollup, of their proportional set sizes (PSS: a page shared by k processes
#     counts 1/k in each, so what forked agents share counts once in all) and unique set sizes
#     (USS: their own pages), per agent;
#  3. realtime at 100 Hz (every agent publishes 100 messages per wall second; dt = 1 ms, rate 1)
#     with the 100-UAV tree for 30 s: the distribution of the lag of every chunk behind
#     wall-clock time (each agent's p50 and p99; the worst), the last step's lag (a growing lag
#     would show there), the samples the monitor had to hold, the CPU time of agents and
#     monitor, their scheduling class (--rt-priority) and the UDP receive buffer overflows.
#
#  4. security: the paper pair, tree15 and a generated 50-UAV tree in lockstep with static
#     discovery (the default), without --security and with protection none / sign / encrypt (wingman security
#     init); the floor's one-way latency and throughput under each protection; a realtime paper
#     run at 100 Hz without and with encryption (worst step lag, convergence).
#
# Besides the tables on stdout, the raw figures go to one dated JSON file,
# $RESULTS/formation-<UTC time>.json (default RESULTS=bench/results; RESULTS= writes none): the
# machine, and per case the sim and run wall times, the time until every UAV was ready, CPU per
# agent and of the monitor, whether the trajectory is byte-identical, the scheduling class the
# agents logged; the security rows; the realtime lag figures. "complete": false when the bench
# stopped early.
#
# Usage: bench/formation.sh [BUILD_DIR]       (default build; DDS domain $DOMAIN, default 60)
# Environment: SIZES="50 100 200" (generated trees), SKIP_LOCKSTEP=1, SKIP_REALTIME=1,
#   SKIP_SECURITY=1, ONLY_SECURITY=1 (sections 1-3 skipped),
#   RUN_ARGS="..." (added to every `wingman run`, e.g. "--discovery server"), RESULTS=DIR.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=tree_scenario.sh
source "$root/bench/tree_scenario.sh"
bin=${1:-$root/build}/bin
domain=${DOMAIN:-60}
sizes=${SIZES:-"50 100 200"}
run_args=${RUN_ARGS:-}
tmp=$(mktemp -d)
results=${RESULTS-$root/bench/results}
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
load_at_start=$(cut -d' ' -f1-3 /proc/loadavg)  # other work on the machine moves every figure
complete=false

# ---- the JSON record ------------------------------------------------------------------------
# Each section appends one JSON object a line to $tmp/<section>.jsonl; write_results assembles
# them at exit (also after a failure, then with "complete": false).
jstr() { printf '"%s"' "$(printf '%s' "$1" | sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' | tr -d '\000-\037')"; }
jnum() {  # a number as JSON (bc's ".5" is 0.5), or null when it is none
  local v=$1
  [[ $v =~ ^(-?)\.([0-9].*)$ ]] && v="${BASH_REMATCH[1]}0.${BASH_REMATCH[2]}"
  if [[ $v =~ ^-?[0-9]+$ ]]; then printf '%s' "$v"
  elif [[ $v =~ ^-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?$ ]]; then printf '%.6g' "$v"
  else printf null; fi
}
jbool() { [ "$1" = identical ] && printf true || printf false; }
jarray() { [ -s "$1" ] && paste -sd, "$1" || true; }  # the lines of a .jsonl file, comma-joined
write_results() {
  [ -n "$results" ] || return 0
  mkdir -p "$results"
  local f
  f="$results/formation-$(date -u -d "$started" +%Y%m%dT%H%M%SZ).json"
  {
    printf '{"bench":"formation","started":%s,"finished":%s,"complete":%s,\n' "$(jstr "$started")" \
      "$(jstr "$(date -u +%Y-%m-%dT%H:%M:%SZ)")" "$complete"
    printf ' "commit":%s,"command":%s,\n' "$(jstr "$(git -C "$root" describe --always --dirty 2>/dev/null || echo unknown)")" \
      "$(jstr "SIZES=\"$sizes\" SKIP_LOCKSTEP=${SKIP_LOCKSTEP:-0} SKIP_REALTIME=${SKIP_REALTIME:-0} SKIP_SECURITY=${SKIP_SECURITY:-0} ONLY_SECURITY=${ONLY_SECURITY:-0} RUN_ARGS=\"$run_args\" DOMAIN=$domain bench/formation.sh")"
    printf ' "machine":{"cores":%s,"cpu":%s,"kernel":%s,"memory_kib":%s,"rt_runtime_us":%s,' "$(nproc)" \
      "$(jstr "$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)")" "$(jstr "$(uname -r)")" \
      "$(jnum "$(awk '/^MemTotal:/ { print $2 }' /proc/meminfo)")" "$(jnum "$(cat /proc/sys/kernel/sched_rt_runtime_us 2>/dev/null)")"
    printf '"load_average_at_start":%s,"load_average_at_end":%s},\n' "$(jstr "$load_at_start")" \
      "$(jstr "$(cut -d' ' -f1-3 /proc/loadavg)")"
    printf ' "lockstep":[%s],\n' "$(jarray "$tmp/lockstep.jsonl")"
    printf ' "lockstep_slope":%s,\n' "$(cat "$tmp/slope.json" 2>/dev/null || echo null)"
    printf ' "security":[%s],\n' "$(jarray "$tmp/security.jsonl")"
    printf ' "realtime":%s}\n' "$(cat "$tmp/realtime.json" 2>/dev/null || echo null)"
  } > "$f.partial" && mv "$f.partial" "$f" && echo "raw figures: $f"
}
trap 'write_results; rm -rf "$tmp"' EXIT
for tool in wingman wingman-agent wingman-monitor wingman_dds_floor; do
  [ -x "$bin/$tool" ] || { echo "error: $bin/$tool not found (./build.sh build)" >&2; exit 2; }
done

if [ "${ONLY_SECURITY:-0}" != 1 ]; then
echo "## Floor (wingman_dds_floor, 2 processes)"
"$bin/wingman_dds_floor" --domain "$domain" --transport shm
"$bin/wingman_dds_floor" --domain "$domain" --transport udp
echo
if [ -x "$bin/wingman_vm_costs" ]; then  # (absent from builds before it)
  echo "## Machine (wingman_vm_costs)"
  "$bin/wingman_vm_costs"
  echo
fi
fi

# Scenarios, 60 s each. A generated tree: every follower starts off its leader, has its own
# (scaled) input effectiveness and a disturbance it must reject.
for s in paper tree15; do
  sed -e "s#topology: ../topology/#topology: $root/topology/#" \
      -e "s/duration: [0-9]* s/duration: 60 s/" "$root/scenarios/$s.yaml" > "$tmp/$s.yaml"
done
tree() {  # tree N DT [SUFFIX] [DURATION] [RECORD_INTERVAL] -> $tmp/treeN[SUFFIX].yaml
  "$bin/wingman" topology generate --shape tree --n "$1" -o "$tmp/tree$1.dot"
  tree_scenario "tree$1" "tree$1.dot" "$2" "${4:-60 s}" "${5:-10 ms}" > "$tmp/tree$1${3:-}.yaml"
}
cases="paper tree15"
for n in $sizes; do tree "$n" "1 ms"; cases="$cases tree$n"; done
[ "${SKIP_LOCKSTEP:-0}" = 1 ] || [ "${ONLY_SECURITY:-0}" = 1 ] && cases=""

now() { date +%s.%N; }
# The agents of the run whose launcher is $1: "n pss_kib uss_kib" summed over them (the fork
# server, which leaves once the last agent is up, left out), one awk over every smaps_rollup.
agents_memory() {
  local p files=()
  for p in $(pgrep -P "$1" -x wingman-agent); do
    grep -qs -- --fork-server "/proc/$p/cmdline" || files+=("/proc/$p/smaps_rollup")
  done
  [ ${#files[@]} -gt 0 ] || { echo "0 0 0"; return; }
  # an agent that has just left is a file awk cannot open: skipped, its share not counted
  awk 'FNR == 1 { n++ } /^Pss:/ { s += $2 } /^Private_(Clean|Dirty):/ { u += $2 }
    END { print n + 0, s + 0, u + 0 }' "${files[@]}" 2>/dev/null
}
# Runs `wingman run ARGS...` (stdout and stderr to $RUN_LOG) while a sampler takes
# agents_memory every second; returns its exit code as soon as it ends (the sampler does not
# delay it; a run shorter than a second may end before a sample sees an agent) and leaves "pss_per_agent_kib uss_per_agent_kib agents" of the sample with the
# largest PSS sum in $tmp/memory.txt ("- - 0" when none saw an agent).
run_sampled() {
  local rc=0 pid sampler
  "$bin/wingman" run "$@" > "$RUN_LOG" 2>&1 &
  pid=$!
  echo "0 0 0" > "$tmp/memory.best"
  ( while kill -0 "$pid" 2>/dev/null; do
      m=$(agents_memory "$pid" | tail -1)
      if [ "$(echo "$m" | cut -d' ' -f2)" -gt "$(cut -d' ' -f2 "$tmp/memory.best")" ] 2>/dev/null; then
        echo "$m" > "$tmp/memory.best"
      fi
      sleep 1
    done ) &
  sampler=$!
  wait "$pid" || rc=$?
  kill "$sampler" 2>/dev/null || true
  wait "$sampler" 2>/dev/null || true
  awk '{ if ($1) printf "%.0f %.0f %d\n", $2 / $1, $3 / $1, $1; else print "- - 0" }' "$tmp/memory.best" > "$tmp/memory.txt"
  return "$rc"
}
# "100 SCHED_RR priority 10": the scheduling class each agent logged (--rt-priority), counted.
scheduling_of() { sed -n 's/.*scheduling: //p' "$@" | sort | uniq -c | sed 's/^ *//' | paste -sd ';' -; }
calc() { echo "$1" | bc -l; }
fmt1() { if [[ $1 =~ ^[0-9]*\.?[0-9]+$ ]]; then printf %.1f "$1"; else printf -; fi; }  # 1 decimal, or -
[ -n "$cases" ] && echo "## Lockstep, 60 s at dt = 1 ms"
[ -n "$cases" ] && printf '%-8s %4s %9s %9s %10s %10s %10s %10s %9s %7s %7s %9s %7s  %s\n' case UAVs "sim [s]" "run [s]" \
  "first [s]" "steady x" "agent CPU" "agent max" "agent MB" "PSS MB" "USS MB" "mon CPU" ratio trajectory
for c in $cases; do
  # exit code 1 (not converged within 60 s) is fine here; 2 is not
  t0=$(now); "$bin/wingman" sim "$tmp/$c.yaml" --out "$tmp/$c-sim" > "$tmp/$c-sim.txt" || [ $? -eq 1 ]; t1=$(now)
  wall_sim=$(calc "$t1 - $t0")
  t0=$(now)
  # shellcheck disable=SC2086
  RUN_LOG="$tmp/$c-run.txt" run_sampled "$tmp/$c.yaml" --out "$tmp/$c-run" --domain "$domain" --plain $run_args ||
    [ $? -eq 1 ] || {  # a result (e.g. tree200 not ready on 2 cores): say it, go on with the rest
      printf '%-8s FAILED: %s\n' "$c" "$(grep -m1 '^error' "$tmp/$c-run.txt" | cut -c1-160)"; continue; }
  t1=$(now)
  wall_run=$(calc "$t1 - $t0")
  first=$(sed -n 's/.*ready after \([0-9.e-]*\) s.*/\1/p' "$tmp/$c-run.txt")
  # the monitor's "60 s simulated in Y s wall" counts from its own start; Y - first is the run
  y=$(sed -n 's/.* simulated in \([0-9.e-]*\) s wall.*/\1/p' "$tmp/$c-run.txt")
  steady=$(calc "60 / ($y - $first)")
  # agent CPU: the agents' own plus the fork server's (their exec and linking, once, and two
  # forks each), spread over them; agent max: the largest agent's own
  read -r n cpu cpumax rss mon < <(awk -F, 'NR > 1 && $1 == "monitor" { mon = $3 + $4; next }
    NR > 1 && $1 == "discovery-server" { next }
    NR > 1 && $1 == "fork-server" { fs = $3 + $4; next }
    NR > 1 { n++; c = $3 + $4; sum += c; if (c > max) max = c; if ($5 > rss) rss = $5 }
    END { printf "%d %.3f %.3f %.1f %.3f\n", n, (sum + fs) / n, max, rss / 1024, mon }' "$tmp/$c-run/processes.csv")
  same=$(cmp -s "$tmp/$c-sim/trajectory.csv" "$tmp/$c-run/trajectory.csv" && echo identical || echo DIFFERENT)
  [ "$c" != paper ] && echo "$n $cpu" >> "$tmp/slope.txt"
  read -r pss uss _ < "$tmp/memory.txt"
  pss_mb=- uss_mb=-
  if [ "$pss" != - ]; then pss_mb=$(calc "$pss / 1024"); uss_mb=$(calc "$uss / 1024"); fi
  printf '{"case":%s,"uavs":%s,"sim_s":%s,"run_s":%s,"ready_s":%s,"steady_x":%s,"cpu_per_agent_s":%s,"cpu_agent_max_s":%s,"agent_peak_mb":%s,"agent_pss_mb":%s,"agent_uss_mb":%s,"monitor_cpu_s":%s,"byte_identical":%s,"scheduling":%s}\n' \
    "$(jstr "$c")" "$(jnum "$n")" "$(jnum "$wall_sim")" "$(jnum "$wall_run")" "$(jnum "$first")" "$(jnum "$steady")" \
    "$(jnum "$cpu")" "$(jnum "$cpumax")" "$(jnum "$rss")" "$(jnum "$pss_mb")" "$(jnum "$uss_mb")" "$(jnum "$mon")" "$(jbool "$same")" \
    "$(jstr "$(scheduling_of "$tmp/$c-run"/logs/*.log)")" >> "$tmp/lockstep.jsonl"
  printf '%-8s %4d %9.3f %9.3f %10.3f %10.1f %10.3f %10.3f %9.1f %7s %7s %9.3f %7.1f  %s\n' "$c" "$n" \
    "$wall_sim" "$wall_run" "$first" "$steady" "$cpu" "$cpumax" "$rss" "$(fmt1 "$pss_mb")" "$(fmt1 "$uss_mb")" "$mon" \
    "$(calc "$wall_run / $wall_sim")" "$same"
done
[ -n "$cases" ] && echo "(sim/run: wall time with start-up; first: time to the first step; steady x: sim
 seconds per wall second after START; agent CPU: mean user+sys per agent [s], the fork
 server's included, agent max: the largest agent's own; agent MB: the largest peak RSS of an agent;
 PSS MB, USS MB: per agent, while the most memory was in use in all (what shares count once);
 mon CPU: the monitor's user+sys [s])"
[ -n "$cases" ] && echo "scheduling of the agents (--rt-priority auto): $(scheduling_of "$tmp"/*-run/logs/*.log)"
if [ -s "$tmp/slope.txt" ]; then  # agent CPU = a + b N, least squares over the trees
  awk '{ n++; sx += $1; sy += $2; sxx += $1 * $1; sxy += $1 * $2; x[n] = $1; y[n] = $2 }
    END { if (n * sxx - sx * sx == 0) { print "CPU per agent against N: needs trees of two sizes"; exit }
          b = (n * sxy - sx * sy) / (n * sxx - sx * sx); a = (sy - b * sx) / n;
          printf "CPU per agent against N (trees): %.4f s + %.5f s x N, i.e. %+.1f ms per 100 more UAVs;", a, b, 100000 * b;
          printf " largest tree / tree15: %.2f\n", y[n] / y[1] }' "$tmp/slope.txt"
  awk '{ n++; sx += $1; sy += $2; sxx += $1 * $1; sxy += $1 * $2; y[n] = $2 }
    END { if (n * sxx - sx * sx == 0) { print "null"; exit }
          b = (n * sxy - sx * sy) / (n * sxx - sx * sx); a = (sy - b * sx) / n;
          printf "{\"cpu_per_agent_s_at_0\":%.4f,\"ms_per_100_uavs\":%.2f,\"largest_over_tree15\":%.3f}\n", a, 100000 * b, y[n] / y[1] }' \
    "$tmp/slope.txt" > "$tmp/slope.json"
fi

# ---- 4. security -----------------------------------------------------------------------------
security() {
  [ -f "$tmp/tree50.yaml" ] || tree 50 "1 ms"
  echo
  echo "## Security: lockstep, 60 s at dt = 1 ms, static discovery (the default of wingman run)"
  printf '%-8s %-8s %9s %10s %10s %10s %9s  %s\n' case security "run [s]" "first [s]" "steady x" \
    "agent CPU" "mon CPU" trajectory
  for c in paper tree15 tree50; do
    "$bin/wingman" sim "$tmp/$c.yaml" --out "$tmp/$c-ssim" > /dev/null || [ $? -eq 1 ]
    for p in off none sign encrypt; do
      args=()
      if [ "$p" != off ]; then
        "$bin/wingman" security init "$tmp/$c.yaml" -o "$tmp/sec-$c-$p" --protection "$p" > /dev/null
        args+=(--security "$tmp/sec-$c-$p")
      fi
      out="$tmp/$c-sec-$p"
      t0=$(now)
      "$bin/wingman" run "$tmp/$c.yaml" --out "$out" --domain "$domain" --plain "${args[@]}" > "$out.txt" 2>&1 ||
        [ $? -eq 1 ] || { echo "$c $p: wingman run failed: $(grep -m1 '^error' "$out.txt")"; continue; }
      t1=$(now)
      first=$(sed -n 's/.*ready after \([0-9.e-]*\) s.*/\1/p' "$out.txt")
      y=$(sed -n 's/.* simulated in \([0-9.e-]*\) s wall.*/\1/p' "$out.txt")
      read -r cpu mon < <(awk -F, 'NR > 1 && $1 == "monitor" { mon = $3 + $4; next }
        NR > 1 && $1 == "discovery-server" { next }
    NR > 1 && $1 == "fork-server" { sum += $3 + $4; next }
        NR > 1 { n++; sum += $3 + $4 } END { printf "%.3f %.3f\n", sum / n, mon }' "$out/processes.csv")
      same=$(cmp -s "$tmp/$c-ssim/trajectory.csv" "$out/trajectory.csv" && echo identical || echo DIFFERENT)
      printf '%-8s %-8s %9.3f %10.3f %10.1f %10.3f %9.3f  %s\n' "$c" "$p" "$(calc "$t1 - $t0")" "$first" \
        "$(calc "60 / ($y - $first)")" "$cpu" "$mon" "$same"
      printf '{"case":%s,"protection":%s,"run_s":%s,"ready_s":%s,"steady_x":%s,"cpu_per_agent_s":%s,"monitor_cpu_s":%s,"byte_identical":%s,"scheduling":%s}\n' \
        "$(jstr "$c")" "$(jstr "$p")" "$(jnum "$(calc "$t1 - $t0")")" "$(jnum "$first")" "$(jnum "$(calc "60 / ($y - $first)")")" \
        "$(jnum "$cpu")" "$(jnum "$mon")" "$(jbool "$same")" "$(jstr "$(scheduling_of "$out"/logs/*.log)")" >> "$tmp/security.jsonl"
    done
  done
  echo "(security off: no --security; none: authentication and access control, no message"
  echo " protection; sign: AES-GMAC on discovery, metadata and payload; encrypt: AES-GCM on the same)"

  echo
  echo "## Security: the floor (wingman_dds_floor) under each protection"
  printf 'digraph floor {\n  lead -> ping [role=nominal];\n  lead -> pong [role=nominal];\n  ping -> pong [role=backup];\n  pong -> ping [role=backup];\n}\n' \
    > "$tmp/floor.dot"
  echo "off:"
  "$bin/wingman_dds_floor" --domain "$domain" --round-trips 1000 --batches 1000
  for p in none sign encrypt; do
    "$bin/wingman" security init "$tmp/floor.dot" -o "$tmp/sec-floor-$p" --protection "$p" > /dev/null
    echo "$p:"
    "$bin/wingman_dds_floor" --domain "$domain" --round-trips 1000 --batches 1000 --security "$tmp/sec-floor-$p"
  done

  echo
  echo "## Security: realtime, paper pair, 100 Hz publishing (dt = 1 ms, rate 1), 60 s"
  sed -e "s/duration: [0-9]* s/duration: 60 s/" "$tmp/paper.yaml" > "$tmp/paper-rt.yaml"
  for p in off encrypt; do
    args=()
    [ "$p" = off ] || args=(--security "$tmp/sec-paper-$p")
    out="$tmp/paper-rt-$p"
    "$bin/wingman" run "$tmp/paper-rt.yaml" --out "$out" --domain "$domain" --plain --clock realtime \
      --publish-rate 100 "${args[@]}" > "$out.txt" 2>&1 || true
    read -r worst last < <(sed -n 's/.*worst lag \([0-9.]*\) ms, last step.s lag \([0-9.]*\) ms.*/\1 \2/p' \
      "$out"/logs/*.log | awk '{ if ($1 > w) w = $1; if ($2 > l) l = $2 } END { printf "%.3f %.3f\n", w, l }')
    printf '%-8s worst step lag %s ms, last step %s ms; %s\n' "$p" "$worst" "$last" \
      "$(grep -m1 -E 'converged:|^error' "$out.txt" || echo '?')"
  done
}
[ "${SKIP_SECURITY:-0}" = 1 ] || security

if [ "${SKIP_REALTIME:-0}" = 1 ] || [ "${ONLY_SECURITY:-0}" = 1 ]; then complete=true; exit 0; fi
echo
echo "## Realtime, 100 Hz publishing (dt = 1 ms, rate 1), 100-UAV tree, 30 s"
tree 100 "1 ms" -rt "30 s" "10 ms"
rcvbuf_errors() { awk '/^Udp:/ { if (seen++) print $6 }' /proc/net/snmp; }  # whole machine
e0=$(rcvbuf_errors)
t0=$(now)
rc=0
# shellcheck disable=SC2086
"$bin/wingman" run "$tmp/tree100-rt.yaml" --out "$tmp/rt" --domain "$domain" --plain --clock realtime --publish-rate 100 $run_args \
  > "$tmp/rt.txt" 2>&1 || rc=$?
if [ "$rc" -eq 2 ]; then  # a result, not a failure of this command: say what happened
  echo "realtime run FAILED (does not keep up): $(grep -m1 '^error:' "$tmp/rt.txt" || tail -1 "$tmp/rt.txt")"
  awk -F, 'NR > 1 && $1 == "discovery-server" { next }
    NR > 1 && $1 == "fork-server" { sum += $3 + $4; next }
    NR > 1 && $1 != "monitor" { n++; sum += $3 + $4 } END { printf "CPU: %.1f s in all %d agents\n", sum, n }' \
    "$tmp/rt/processes.csv"
  printf '{"completed":false,"error":%s,"scheduling":%s}\n' "$(jstr "$(grep -m1 '^error:' "$tmp/rt.txt" || tail -1 "$tmp/rt.txt")")" \
    "$(jstr "$(scheduling_of "$tmp"/rt/logs/*.log)")" > "$tmp/realtime.json"
  complete=true
  exit 0
fi
t1=$(now)
read -r worst last < <(sed -n 's/.*worst lag \([0-9.]*\) ms, last step.s lag \([0-9.]*\) ms.*/\1 \2/p' \
  "$tmp"/rt/logs/*.log | awk '{ if ($1 > w) w = $1; if ($2 > l) l = $2 } END { printf "%.3f %.3f\n", w, l }')
# Each agent's p50 and p99 of its chunks' lags: the median agent, the worst agent, and how many
# agents stay under one publish period (10 ms) at p99.
sed -n 's/.*lag p50 \([0-9.]*\) ms, p99 \([0-9.]*\) ms over \([0-9]*\) chunks.*/\1 \2 \3/p' "$tmp"/rt/logs/*.log \
  > "$tmp/lags.txt"
p50="" p99="" p99worst="" under="" lagged=""
if [ -s "$tmp/lags.txt" ]; then
  p50=$(sort -k1 -g "$tmp/lags.txt" | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }')
  read -r p99 p99worst under lagged < <(sort -k2 -g "$tmp/lags.txt" | awk '{ v[NR] = $2; if ($2 < 10) under++ }
    END { printf "%.3f %.3f %d %d\n", v[int((NR + 1) / 2)], v[NR], under, NR }')
  echo "lag behind the wall clock, per agent over its chunks: p50 median $p50 ms, p99 median $p99 ms, p99 worst $p99worst ms; p99 under one period (10 ms): $under of $lagged agents"
fi
# How far behind the monitor's clock each agent's step 0 is (START's delivery): a lag the
# per-chunk figures above do not include.
read -r start_min start_med start_max < <(sed -n 's/.*START reached us \([0-9.]*\) ms after it was sent.*/\1/p' \
  "$tmp"/rt/logs/*.log | sort -g | awk '{ v[NR] = $1 } END { if (NR) print v[1], v[int((NR + 1) / 2)], v[NR]; else print "- - -" }')
[ "$start_min" = - ] || echo "START reached the agents after min $start_min / median $start_med / max $start_max ms"
# The scheduling class the agents got (--rt-priority auto: SCHED_RR when permitted), and the UDP
# datagrams the kernel dropped for full receive buffers during the run (the whole machine's).
rt_scheduling=$(scheduling_of "$tmp"/rt/logs/*.log)
rcv=$(( $(rcvbuf_errors) - e0 ))
echo "agents' scheduling: $rt_scheduling; UDP receive buffer errors during the run: $rcv"
held=$(sed -n 's/.*"held_steps": \([0-9]*\).*/\1/p' "$tmp/rt/summary.json")
rt_wall=$(calc "$t1 - $t0")
rt_first=$(sed -n 's/.*ready after \([0-9.e-]*\) s.*/\1/p' "$tmp/rt.txt")
printf 'wall %.2f s (30 s simulated, after %s s to first step); worst step lag of any agent %s ms;\n' \
  "$rt_wall" "$rt_first" "$worst"
printf 'largest lag at the last step %s ms; samples the monitor held: %s\n' "$last" "${held:-0}"
read -r rt_cpu rt_mon rt_n rt_all < <(awk -F, 'NR > 1 && $1 == "monitor" { mon = $3 + $4; next }
  NR > 1 && $1 == "discovery-server" { next }
    NR > 1 && $1 == "fork-server" { sum += $3 + $4; next } NR > 1 { n++; sum += $3 + $4 }
  END { printf "%.3f %.3f %d %.1f\n", sum / n, mon, n, sum }' "$tmp/rt/processes.csv")
echo "CPU: $rt_cpu s per agent (mean), monitor $rt_mon s, all $rt_n agents $rt_all s over 30 s"
converged=$(grep -E "converged:" "$tmp/rt.txt" || true)
[ -z "$converged" ] || echo "$converged"
# When the followers came within the tolerance to stay (the table's last column), against the
# in-process run of the same scenario: a jitter buffer too shallow for the machine shows here
# first (docs/performance.md#playout-default).
after() { awk '$1 ~ /^uav/ && $(NF-1) == "yes" { print $NF }' "$1" | sort -g |
  awk '{ v[NR] = $1 } END { if (NR) print v[1], v[int((NR + 1) / 2)], v[NR], NR; else print "- - - 0" }'; }
"$bin/wingman" sim "$tmp/tree100-rt.yaml" --out "$tmp/rt-sim" > "$tmp/rt-sim.txt" 2>&1 || true
read -r a_min a_med a_max a_n < <(after "$tmp/rt.txt")
read -r s_min s_med s_max s_n < <(after "$tmp/rt-sim.txt")
echo "converged after: min $a_min / median $a_med / max $a_max s ($a_n followers); in process: min $s_min / median $s_med / max $s_max s ($s_n followers)"
printf '{"completed":true,"uavs":100,"publish_rate_hz":100,"sim_s":30,"wall_s":%s,"ready_s":%s,"scheduling":%s,' \
  "$(jnum "$rt_wall")" "$(jnum "$rt_first")" "$(jstr "$rt_scheduling")" > "$tmp/realtime.json"
printf '"lag_ms":{"p50_median_agent":%s,"p99_median_agent":%s,"p99_worst_agent":%s,"agents_p99_under_10ms":%s,"agents":%s,"worst_step":%s,"last_step_worst":%s},' \
  "$(jnum "$p50")" "$(jnum "$p99")" "$(jnum "$p99worst")" "$(jnum "$under")" "$(jnum "$lagged")" "$(jnum "$worst")" \
  "$(jnum "$last")" >> "$tmp/realtime.json"
printf '"start_delay_ms":{"min":%s,"median":%s,"max":%s},"udp_rcvbuf_errors":%s,"monitor_held_samples":%s,' \
  "$(jnum "$start_min")" "$(jnum "$start_med")" "$(jnum "$start_max")" "$(jnum "$rcv")" "$(jnum "${held:-0}")" >> "$tmp/realtime.json"
printf '"cpu_per_agent_s":%s,"monitor_cpu_s":%s,"converged":%s,' "$(jnum "$rt_cpu")" "$(jnum "$rt_mon")" "$(jstr "$converged")" \
  >> "$tmp/realtime.json"
printf '"converged_after_s":{"min":%s,"median":%s,"max":%s,"followers":%s},"in_process_converged_after_s":{"min":%s,"median":%s,"max":%s,"followers":%s}}\n' \
  "$(jnum "$a_min")" "$(jnum "$a_med")" "$(jnum "$a_max")" "$(jnum "$a_n")" \
  "$(jnum "$s_min")" "$(jnum "$s_med")" "$(jnum "$s_max")" "$(jnum "$s_n")" >> "$tmp/realtime.json"
complete=true
