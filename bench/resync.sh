#!/usr/bin/env bash
# bench/resync.sh: re-synchronisation after a gap (reference.h, "Re-synchronisation"), as a
# table. On generated binary trees (`wingman topology generate --shape tree`, the scenario of
# bench/formation.sh), one link is cut in the transient and restored: cuts of LENGTHS seconds
# starting at STARTS seconds, on trees of SIZES UAVs, each under two networks: `hold` (the
# follower flies through the cut on its last sample: stale_after 10 ms, leader_timeout 20 s)
# and `failover` (the defaults: it fails over to its grandparent after 1 s and back on the
# restore). Every case runs `wingman sim` and prints whether it stayed finite and converged,
# the slowest follower's convergence time and the largest input after the restore.
#
# Usage: bench/resync.sh [BUILD_DIR]           (default build)
# Environment: SIZES="15 50 100", STARTS="0.1 0.5 2", LENGTHS="1 3 10", NETWORKS="hold failover",
#   DURATION="120 s", RESYNC="" (a `resync:` value for the network section, e.g. off or 0.2 s),
#   LINK_15, LINK_50, LINK_100 (the link cut; defaults lead -> uav01's subtree at depth 2:
#   uav01 -> uav03, uav05 -> uav11, uav11 -> uav23), LOCKSTEP=1 (also `wingman run --clock
#   lockstep` on each case and compare its trajectory with the simulator's; DOMAIN, default 92),
#   KEEP=DIR (keep every case's records there).
# Exit status: 0 when every case stayed finite and converged (and lockstep was byte-identical).
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=tree_scenario.sh
source "$root/bench/tree_scenario.sh"
bin=${1:-$root/build}/bin
sizes=${SIZES:-"15 50 100"}
starts=${STARTS:-"0.1 0.5 2"}
lengths=${LENGTHS:-"1 3 10"}
networks=${NETWORKS:-"hold failover"}
duration=${DURATION:-120 s}
domain=${DOMAIN:-92}
tmp=${KEEP:-$(mktemp -d)}
mkdir -p "$tmp"
[ -n "${KEEP:-}" ] || trap 'rm -rf "$tmp"' EXIT

link_for() {
  case $1 in
    15) echo "${LINK_15:-uav01 -> uav03}" ;;
    50) echo "${LINK_50:-uav05 -> uav11}" ;;
    100) echo "${LINK_100:-uav11 -> uav23}" ;;
    *) echo "${LINK:-uav01 -> uav03}" ;;
  esac
}

scenario() {  # scenario N NAME NETWORK EVENTS -> $tmp/NAME.yaml
  { tree_scenario "$2" "tree$1.dot" "1 ms" "$duration" "10 ms"
    printf 'network: %s\nevents: %s\n' "$3" "$4"; } > "$tmp/$2.yaml"
}

# The largest |input| of any UAV after step `after` [s], and at what time and which UAV.
largest_input() {
  awk -F, -v after="$2" 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i ~ /^delta_/) c[i] = 1; next }
    $1 > after { for (i in c) { v = $i < 0 ? -$i : $i; if (v > m) { m = v; t = $1; u = $2 } } }
    END { printf "%.3g (%.3f s, %s)", m, t, u }' "$1"
}

fail=0
printf '%-5s %-9s %-16s %6s %6s  %-10s %-9s %-24s %s\n' N network link "at[s]" "cut[s]" result "slowest" "largest input after" lockstep
for n in $sizes; do
  [ -f "$tmp/tree$n.dot" ] || "$bin/wingman" topology generate --shape tree --n "$n" -o "$tmp/tree$n.dot" >/dev/null
  link=$(link_for "$n")
  for net in $networks; do
    case $net in
      hold) nw="stale_after: 10 ms, leader_timeout: 20 s" ;;
      failover) nw="" ;;
      *) echo "unknown network '$net' (hold or failover)" >&2; exit 2 ;;
    esac
    [ -n "${RESYNC:-}" ] && nw="${nw:+$nw, }resync: $RESYNC"
    for at in $starts; do
      for len in $lengths; do
        back=$(awk -v a="$at" -v l="$len" 'BEGIN { print a + l }')
        name="tree$n-$net-at$at-cut$len"
        scenario "$n" "$name" "{$nw}" "[{at: $at s, cut: $link}, {at: $back s, restore: $link}]"
        out="$tmp/$name"
        "$bin/wingman" sim "$tmp/$name.yaml" --out "$out/sim" > "$out.sim.txt" 2>&1
        rc=$?
        if [ $rc -eq 0 ]; then result=converged
        elif [ $rc -eq 1 ]; then result="NOT-conv"
        elif grep -q "no longer finite" "$out.sim.txt"; then result=diverged
        else result="error-$rc"; fi
        slowest=$(sed -n 's/.*"converge_time": \([0-9.e+-]*\).*/\1/p' "$out/sim/summary.json" 2>/dev/null |
                  sort -g | tail -1 | awk '{ printf "%.1f", $1 }')
        [ -n "$slowest" ] || slowest=-
        largest=-
        [ -f "$out/sim/trajectory.csv" ] && largest=$(largest_input "$out/sim/trajectory.csv" "$back")
        ls=-
        if [ "${LOCKSTEP:-0}" = 1 ] && [ $rc -le 1 ]; then
          if "$bin/wingman" run "$tmp/$name.yaml" --out "$out/run" --domain "$domain" --plain > "$out.run.txt" 2>&1 &&
             cmp -s "$out/sim/trajectory.csv" "$out/run/trajectory.csv"; then ls=identical; else ls=DIFFERENT; fail=1; fi
        fi
        [ "$result" = converged ] || fail=1
        printf '%-5s %-9s %-16s %6s %6s  %-10s %-9s %-24s %s\n' "$n" "$net" "$link" "$at" "$len" "$result" "$slowest" "$largest" "$ls"
      done
    done
  done
done
exit $fail
