#!/usr/bin/env bash
# wingman's one entry point for users and CI:
#   ./build.sh demo            install dependencies, build, run the demo
#   ./build.sh test            install dependencies, build, run every test (CTest) and a short fuzz
#   ./build.sh build           install dependencies and build only
#   ./build.sh fuzz [SECONDS]  build the libFuzzer target with clang + ASan/UBSan and fuzz the
#                              topology loader for SECONDS (default 60)
# Environment: BUILD_DIR (default build), JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "$0")"
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmd=${1:-build}

deps() { scripts/install-deps.sh; }

build() {
  deps
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DWINGMAN_WERROR=ON >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

fuzz() {
  local seconds=${1:-60} dir="${BUILD_DIR}-fuzz"
  deps
  CXX=clang++ cmake -S . -B "$dir" -G Ninja -DWINGMAN_FUZZ=ON -DWINGMAN_TESTS=OFF -DWINGMAN_BENCH=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all" \
    >/dev/null
  cmake --build "$dir" -j "$JOBS" --target fuzz_topology
  mkdir -p "$dir/corpus"
  echo "fuzzing the topology loader for ${seconds}s (corpus: $dir/corpus)"
  # Seeds: the examples and the bad-file corpus. A crash leaves crash-* in $dir and fails.
  if ! "$dir/bin/fuzz_topology" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$dir/" -dict=tests/fuzz/dot.dict \
    "$dir/corpus" topology tests/topology/bad >"$dir/fuzz.log" 2>&1; then
    tail -n 80 "$dir/fuzz.log"
    echo "fuzz: FAILED (log: $dir/fuzz.log; the input is $dir/crash-* or similar)" >&2
    return 1
  fi
  grep -E '^(Done|stat::)' "$dir/fuzz.log"
}

case "$cmd" in
  build) build ;;
  test)
    build
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 300
    fuzz "${FUZZ_SECONDS:-30}"
    ;;
  demo)
    build
    bin="$BUILD_DIR/bin/wingman"
    out=${OUT:-out/demo}
    mkdir -p "$out"
    for f in topology/*.dot; do "$bin" topology check "$f"; done
    echo
    "$bin" topology show topology/backup9.dot
    echo
    for f in topology/*.dot; do
      name=$(basename "$f" .dot)
      "$bin" topology render "$f" -o "$out/$name.svg" >/dev/null
      "$bin" topology render "$f" -o "$out/$name.png" >/dev/null
    done
    echo "drawings in $out/"
    echo
    "$bin" compare scenarios/paper.yaml --out "$out/compare"
    echo
    "$bin" run scenarios/paper.yaml --out "$out/paper" --plain
    echo
    "$bin" run scenarios/tree15.yaml --out "$out/tree15" --plain
    ;;
  fuzz) fuzz "${2:-60}" ;;
  *) echo "usage: $0 demo|test|build|fuzz [SECONDS]" >&2; exit 2 ;;
esac
