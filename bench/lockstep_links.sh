#!/usr/bin/env bash
# bench/lockstep_links.sh: lockstep `wingman-agent`s and `wingman-monitor` of the v7 formation
# across three network namespaces ("hosts"), every packet between them through wingman_linkem
# (tests/linkem.cpp: one-way delay and per-packet loss over TUN devices, in place of tc netem,
# which this kernel lacks), over a grid of delays and losses. For each cell: the wall time of
# the run (the monitor's start to its end), the packets the relay dropped, and whether
# trajectory.csv is byte-identical to `wingman sim`'s of the same scenario. Placement and
# discovery as in bench/links.sh (the monitor in namespace 0, UAV k in namespace k % 3; static
# discovery, UDP only): every leader-follower edge and most record streams cross the link.
#
# Usage: bench/lockstep_links.sh [BUILD_DIR]   (root: ip netns, TUN)
# Environment:
#   DELAYS    one-way delays [ms] (default "0 10 20 50")
#   LOSSES    packet loss probabilities (default "0 0.01 0.05 0.1")
#   FLIGHTS   flight durations [s] (default "90"; e.g. "10 30 90" for the linearity rows)
#   REPEAT    runs per cell (default 1), interleaved over the grid
#   BATCH     --batch (default 0: the agents' default)
#   SEED      the relay's loss seed (default 7; run r uses SEED + r)
#   DOMAIN    DDS domain (default 65); KEEP=DIR keeps every run's logs and outputs there.
#   RUN_ARGS  more options for the agents and the monitor
# Prints one line per run: the cell, the wall time [s], the packets the relay dropped, the
# trajectory (identical, DIFFERENT or FAILED), the megabytes the relay forwarded (the clean run
# shows what the data need, the rest is repair), the datagrams dropped at full UDP receive
# buffers and the IP datagrams whose reassembly failed (summed over the namespaces).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build}/bin
delays=${DELAYS:-0 10 20 50}
losses=${LOSSES:-0 0.01 0.05 0.1}
flights=${FLIGHTS:-90}
repeat=${REPEAT:-1}
batch=${BATCH:-0}
seed=${SEED:-7}
domain=${DOMAIN:-65}
read -r -a run_args <<< "${RUN_ARGS:-}"
for b in wingman wingman-agent wingman-monitor wingman_linkem; do
  [ -x "$bin/$b" ] || { echo "bench/lockstep_links.sh: $bin/$b missing (./build.sh build)" >&2; exit 2; }
done
# shellcheck source=three_hosts.sh
source "$root/bench/three_hosts.sh"
tmp=$(mktemp -d)
three_hosts ls 10.166.0
pids=()
cleanup() {
  three_hosts_down
  if [ -n "${KEEP:-}" ]; then mkdir -p "$KEEP" && cp -r "$tmp"/. "$KEEP"/; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
three_hosts_up
now() { date +%s.%N; }
# counters: UDP receive-buffer drops and failed IP reassemblies, summed over the namespaces
counters() {
  local n rcvbuf=0 reasm=0
  for n in "${ns[@]}"; do
    read -r a b < <(ip netns exec "$n" awk '/^Udp:/ && $2 ~ /^[0-9]/ { u = $6 } /^Ip:/ && $2 ~ /^[0-9]/ { r = $17 }
                                            END { print u, r }' /proc/net/snmp)
    rcvbuf=$((rcvbuf + a)); reasm=$((reasm + b))
  done
  echo "$rcvbuf $reasm"
}

# scenario FLIGHT: v7 with that duration, and `wingman sim`'s trajectory of it
scenario() {
  local f=$1
  [ -f "$tmp/v7-$f.yaml" ] && return
  sed -e "s/duration: [0-9]* s/duration: $f s/" -e "s#topology: ../topology/#topology: $root/topology/#" \
    "$root/scenarios/v7.yaml" > "$tmp/v7-$f.yaml"
  "$bin/wingman" sim "$tmp/v7-$f.yaml" --out "$tmp/sim-$f" > /dev/null || [ $? -eq 1 ]
}

# run DELAY LOSS FLIGHT R: one lockstep formation through a fresh relay
run() {
  local d=$1 l=$2 f=$3 r=$4 label="d$1-l$2-f$3-r$4"
  start_relay "$tmp/$label-linkem.txt" "$d" "$l" $((seed + r))
  local common=(--scenario "$tmp/v7-$f.yaml" --domain "$domain" --run "ll-$label-$$" --clock lockstep
                --transport udp --discovery static --hosts "$hosts" --start-timeout 60 --stall-timeout 60
                --batch "$batch" "${run_args[@]}")
  local t0 c0 c1
  c0=$(counters)
  t0=$(now)
  fly_formation "$tmp/$label" "${common[@]}"
  local elapsed lost same
  elapsed=$(echo "$(now) - $t0" | bc)
  kill -TERM "$relay"; wait "$relay" || true
  c1=$(counters)
  lost=$(grep -o 'lost [0-9]*' "$tmp/$label-linkem.txt" | cut -d' ' -f2 || echo '?')
  local mb rcvbuf reasm
  mb=$(grep -o '([0-9]* bytes)' "$tmp/$label-linkem.txt" | tr -dc 0-9)
  rcvbuf=$(( ${c1% *} - ${c0% *} )); reasm=$(( ${c1#* } - ${c0#* } ))
  if [ "$rc" -gt 1 ]; then same=FAILED
  elif cmp -s "$tmp/sim-$f/trajectory.csv" "$tmp/$label/trajectory.csv"; then same=identical
  else same=DIFFERENT; fi
  printf '%s %s %s %s %.2f %s %s %s %s %s\n' "$d" "$l" "$f" "$r" "$elapsed" "$lost" "$same" \
    "$(( ${mb:-0} / 1000000 ))" "$rcvbuf" "$reasm"
}

echo "# v7 lockstep across 3 namespaces; batch ${batch} (0: default); $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# delay_ms loss flight_s run wall_s lost trajectory relay_MB rcvbuf_drops reasm_fails"
for f in $flights; do scenario "$f"; done
for r in $(seq 0 $((repeat - 1))); do
  for f in $flights; do
    for d in $delays; do
      for l in $losses; do run "$d" "$l" "$f" "$r"; done
    done
  done
done
echo "# load at the end $(cut -d' ' -f1-3 /proc/loadavg)"
