# bench/three_hosts.sh: v7 across three network namespaces ("hosts") with every packet between
# them through wingman_linkem, sourced by bench/links.sh and bench/lockstep_links.sh so that both
# fly the same placement. As in tests/hosts_test.cpp: the monitor in namespace 0, UAV k of
# (lead, left1, left2, left3, right1, right2, right3) in namespace k % 3, so every
# leader-follower edge crosses the link; static discovery through a host map.
#
# three_hosts TAG NET: sets `ns` (three namespace names, unique to this shell), `ips` (NET.1 to
#   NET.3), `uavs` and `hosts` (the --hosts map); creates nothing, so that a cleanup trap set
#   after it may always delete "${ns[@]}".
# three_hosts_up: creates the namespaces (loopback up).
# three_hosts_down: kills every process in `pids` (-9), reaps them and deletes the namespaces;
#   for the caller's cleanup trap (safe before three_hosts_up and when called twice).
# start_relay LOG DELAY_MS LOSS SEED: starts wingman_linkem between the namespaces, its output in
#   LOG, and waits (5 s at most) until it is ready; sets `relay` to its pid and adds it to `pids`.
# fly_formation OUT_PREFIX OPTIONS...: the monitor (--out OUT_PREFIX, output in
#   OUT_PREFIX-monitor.txt) and every agent (OUT_PREFIX-UAV.log) with OPTIONS, each in its
#   namespace; waits for all of them and sets `rc` to the monitor's exit code.
three_hosts() {
  ns=("wm$1$$a" "wm$1$$b" "wm$1$$c")
  ips=("$2.1" "$2.2" "$2.3")
  uavs=(lead left1 left2 left3 right1 right2 right3)
  hosts="monitor=${ips[0]}:1"
  local next=(2 2 2) k h
  for k in "${!uavs[@]}"; do
    h=$((k % 3)); hosts+=",${uavs[$k]}=${ips[$h]}:${next[$h]}"; next[$h]=$((next[$h] + 1))
  done
}

three_hosts_up() {
  local n
  for n in "${ns[@]}"; do ip netns add "$n"; ip -n "$n" link set lo up; done
}

three_hosts_down() {
  local p n
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  for n in "${ns[@]}"; do ip netns del "$n" 2>/dev/null || true; done
}

start_relay() {
  "$bin/wingman_linkem" --ns "${ns[0]}=${ips[0]}" --ns "${ns[1]}=${ips[1]}" --ns "${ns[2]}=${ips[2]}" \
    --delay-ms "$2" --loss "$3" --seed "$4" > "$1" 2>&1 &
  relay=$!
  pids+=("$relay")
  for _ in $(seq 100); do grep -q 'linkem: ready' "$1" && break; sleep 0.05; done
  grep -q 'linkem: ready' "$1" || { cat "$1"; exit 1; }
}

fly_formation() {
  local out=$1 k a mon agents=()
  shift
  ip netns exec "${ns[0]}" "$bin/wingman-monitor" "$@" --out "$out" --plain > "$out-monitor.txt" 2>&1 &
  mon=$!
  for k in "${!uavs[@]}"; do
    ip netns exec "${ns[$((k % 3))]}" "$bin/wingman-agent" "$@" --uav "${uavs[$k]}" \
      > "$out-${uavs[$k]}.log" 2>&1 &
    agents+=($!)
  done
  rc=0
  wait "$mon" || rc=$?
  for a in "${agents[@]}"; do wait "$a" || true; done
}
