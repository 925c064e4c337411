#!/usr/bin/env bash
# bench/web_cold.sh: what the dashboard adds to a cold `./build.sh test`
# (docs/performance.md#cold-install).
#
#   apt  for each package set, in a fresh `debootstrap --variant=minbase bookworm` chroot (with
#        bookworm-updates and bookworm-security, as a CI machine has them):
#        `apt-get update && apt-get install -y --no-install-recommends SET`, timed. Sets:
#          chromium                what install-deps.sh adds where node and npm are present
#          nodejs npm chromium     what it adds on a bare Debian (no node)
#        A bare chroot is an upper bound: on a real cold run the rest of install-deps.sh's
#        packages share some of these dependencies (X11 and font libraries, via graphviz).
#   npm  `npm ci` of web/ and tests/web with an empty cache, on this machine (its own node and
#        npm; the registry as this machine reaches it), timed.
# The web tests' own time is CTest's: `ctest -R Web` in the build folder.
# Usage (root, debootstrap installed): bench/web_cold.sh [WORK_DIR]   (default /tmp/wingman-web-cold;
# removed at the end). Environment: MIRROR (default http://deb.debian.org/debian),
# SECURITY_MIRROR (default http://deb.debian.org/debian-security), SETS ("|"-separated, default
# "chromium|nodejs npm chromium").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-/tmp/wingman-web-cold}
mirror=${MIRROR:-http://deb.debian.org/debian}
security=${SECURITY_MIRROR:-http://deb.debian.org/debian-security}
IFS='|' read -r -a sets <<<"${SETS:-chromium|nodejs npm chromium}"
[ "$(id -u)" -eq 0 ] || { echo "error: needs root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || { echo "error: debootstrap missing" >&2; exit 2; }
command -v npm >/dev/null || { echo "error: npm missing" >&2; exit 2; }
[ ! -e "$work" ] || { echo "error: $work exists (remove it first)" >&2; exit 2; }

cleanup() {
  # Unmount before removing; --one-file-system so that nothing mounted below is ever removed.
  for m in "$work"/root/proc; do mountpoint -q "$m" 2>/dev/null && umount "$m"; done
  rm -rf --one-file-system "$work"
}
trap cleanup EXIT
mkdir -p "$work"
now() { date +%s.%N; }
elapsed() { echo "$1 $2" | awk '{printf "%.1f", $2 - $1}'; }

echo "debootstrap (not counted)..."
t0=$(now)
debootstrap --variant=minbase bookworm "$work/base" "$mirror" >"$work/debootstrap.log" 2>&1 ||
  { tail -n 20 "$work/debootstrap.log"; exit 1; }
cat >"$work/base/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb $security bookworm-security main
EOF
rm -rf "$work"/base/var/lib/apt/lists/* "$work"/base/var/cache/apt/archives/*.deb
echo "  $(elapsed "$t0" "$(now)") s"

for set in "${sets[@]}"; do
  rm -rf --one-file-system "$work/root"
  cp -a "$work/base" "$work/root"
  mount -t proc proc "$work/root/proc"
  t0=$(now)
  chroot "$work/root" /usr/bin/env DEBIAN_FRONTEND=noninteractive sh -c \
    "apt-get update -q && apt-get install -y -q --no-install-recommends $set" >"$work/apt.log" 2>&1 ||
    { tail -n 30 "$work/apt.log"; exit 1; }
  t1=$(now)
  umount "$work/root/proc"
  summary=$(grep -E '^[0-9]+ upgraded, [0-9]+ newly installed' "$work/apt.log" || true)
  fetched=$(grep -E '^Need to get ' "$work/apt.log" | tail -n 1 || true)
  echo "apt [$set]: $(elapsed "$t0" "$t1") s ($summary; $fetched)"
done

for d in web tests/web; do
  dir="$work/npm/$d" cache="$work/npm-cache/$d"
  mkdir -p "$dir" "$cache"
  cp "$root/$d/package.json" "$root/$d/package-lock.json" "$dir"
  t0=$(now)
  (cd "$dir" && npm ci --cache "$cache" --no-audit --no-fund --loglevel=error >/dev/null)
  echo "npm ci [$d]: $(elapsed "$t0" "$(now)") s ($(du -sh "$dir/node_modules" | cut -f1) in node_modules)"
done
echo "node $(node --version), npm $(npm --version)"
