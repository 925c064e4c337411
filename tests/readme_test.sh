#!/usr/bin/env bash
# tests/readme_test.sh README BUILD_DIR: runs README's runnable commands as written and checks
# that they print what README says they print.
#
# A runnable block is a ```sh fenced block right after a line `<!-- test -->` (or
# `<!-- test: OPTION -->`). The block runs as one bash script (`set -e`), from a fresh temporary
# folder that holds `topology/` and `scenarios/` (links to the source tree's) and `build/` (a
# link to BUILD_DIR), so every command runs exactly as a user types it at the repository's root
# and whatever it writes (out/, sec/) lands in the temporary folder. Each line of the block that
# starts with `#> ` is output README promises: the rest of the line must appear, as it is, in
# the block's output (stdout and stderr). The block must exit 0, unless an option says otherwise.
# Options:
#   exit N       the block must exit N
#   background   the block keeps running (a server): wait until every `#> ` line has appeared,
#                GET every http://HOST:PORT/PATH named on a `#> ` line (it must answer 200),
#                then interrupt it (SIGINT, as Ctrl-C) and expect it to exit 0
# Every block has a deadline (BLOCK_TIMEOUT seconds, default 120); a block that passes it fails.
set -uo pipefail
readme=${1:?usage: readme_test.sh README BUILD_DIR}
build=${2:?usage: readme_test.sh README BUILD_DIR}
readme=$(cd "$(dirname "$readme")" && pwd)/$(basename "$readme")
build=$(cd "$build" && pwd)
src=$(dirname "$readme")
name=$(basename "$readme")
deadline=${BLOCK_TIMEOUT:-120}
work=$(mktemp -d "${TMPDIR:-/tmp}/wingman-readme.XXXXXX")
keep=${KEEP:-0}  # KEEP=1 keeps the temporary folder (it is kept anyway when a block fails)
cleanup() { if [ "$keep" = 1 ]; then echo "kept $work" >&2; else rm -rf "$work"; fi; }
trap cleanup EXIT

# Split README into blocks: block_N.sh (the commands), block_N.opt (the marker's option),
# block_N.line (where it starts in README).
awk -v dir="$work" -v name="$name" '
  /^<!-- test(:[^>]*)? -->[[:space:]]*$/ {
    opt = $0; sub(/^<!-- test:? */, "", opt); sub(/ *-->[[:space:]]*$/, "", opt)
    marked = NR; next }
  marked && /^```sh[[:space:]]*$/ {
    n++; inside = 1; f = dir "/block_" n
    print opt > (f ".opt"); print NR > (f ".line"); printf "" > (f ".sh")
    marked = 0; next }
  marked && !/^[[:space:]]*$/ { printf "%s:%d: a <!-- test --> marker must be followed by a ```sh block\n", name, marked > "/dev/stderr"; bad = 1; marked = 0 }
  inside && /^```/ { inside = 0; close(f ".sh"); next }
  inside { print >> (f ".sh") }
  END { if (inside) { print name ": a runnable block is not closed" > "/dev/stderr"; bad = 1 }
        exit bad }' "$readme" || exit 1
blocks=$(find "$work" -maxdepth 1 -name 'block_*.sh' | wc -l)
[ "$blocks" -gt 0 ] || { echo "no runnable block in $readme (none marked <!-- test -->)" >&2; exit 1; }

# GET http://HOST:PORT/PATH with bash's /dev/tcp: prints the status code.
http_status() {
  local url=$1 hostport path host port line
  hostport=${url#http://}; path=/${hostport#*/}; hostport=${hostport%%/*}
  [ "$path" = "/$hostport" ] && path=/
  host=${hostport%:*}; port=${hostport##*:}
  exec 3<>"/dev/tcp/$host/$port" || return 1
  printf 'GET %s HTTP/1.1\r\nHost: %s\r\nConnection: close\r\n\r\n' "$path" "$hostport" >&3
  IFS= read -r -t 10 line <&3 || line=""
  exec 3<&- 3>&-
  line=${line%$'\r'}; echo "${line#* }" | cut -d' ' -f1
}

failed=0
for ((i = 1; i <= blocks; i++)); do
  f="$work/block_$i"
  at=$(cat "$f.line"); opt=$(cat "$f.opt")
  mapfile -t expect < <(sed -n 's/^[[:space:]]*#> //p' "$f.sh")
  dir="$work/run_$i"
  mkdir -p "$dir"
  ln -s "$src/topology" "$dir/topology"
  ln -s "$src/scenarios" "$dir/scenarios"
  ln -s "$build" "$dir/build"
  out="$dir/output.txt"
  want_exit=0
  case "$opt" in
    "" | background) ;;
    "exit "[0-9]*) want_exit=${opt#exit } ;;
    *) echo "$name:$at: unknown test option '$opt'" >&2; failed=1; continue ;;
  esac
  echo "== $name:$at ${opt:+($opt) }$(grep -v -e '^[[:space:]]*#' -e '^[[:space:]]*$' "$f.sh" | head -1)"
  # A process group of its own, so that SIGINT reaches every process it starts, as Ctrl-C does,
  # and a block past its deadline is killed whole.
  (cd "$dir" && exec setsid bash -e "$f.sh") > "$out" 2>&1 &
  pid=$!
  if [ "$opt" = background ]; then
    seen=0
    for ((t = 0; t < deadline * 10; t++)); do
      seen=1
      for e in "${expect[@]}"; do grep -qF -- "$e" "$out" || { seen=0; break; }; done
      [ "$seen" = 1 ] && break
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    if [ "$seen" = 1 ]; then
      for e in "${expect[@]}"; do
        for url in $(grep -oE 'http://[^ )`]+' <<<"$e"); do
          code=$(http_status "$url")
          [ "$code" = 200 ] || { echo "$name:$at: GET $url answered '${code:-nothing}', not 200" >&2; failed=1; }
        done
      done
    else
      echo "$name:$at: what README says it prints did not all appear within $deadline s" >&2
    fi
    kill -INT -- "-$pid" 2>/dev/null
    limit=300  # 30 s to end after the interrupt
  else
    limit=$((deadline * 10))
  fi
  for ((t = 0; t < limit; t++)); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$pid" 2>/dev/null; then
    echo "$name:$at: still running after $((limit / 10)) s; killed" >&2
    kill -KILL -- "-$pid" 2>/dev/null
  fi
  wait "$pid"; rc=$?
  ok=1
  [ "$rc" = "$want_exit" ] || { echo "$name:$at: exited $rc, README says $want_exit" >&2; ok=0; }
  for e in "${expect[@]}"; do
    grep -qF -- "$e" "$out" || { echo "$name:$at: README says it prints '$e'; it did not" >&2; ok=0; }
  done
  if [ "$ok" = 0 ]; then
    failed=1
    echo "--- its output ---" >&2; tail -n 40 "$out" >&2; echo "---" >&2
  fi
done
[ "$failed" = 0 ] || { keep=1; echo "$name: FAILED" >&2; exit 1; }
echo "$name: all $blocks runnable blocks ran as written and printed what README says"
