#!/usr/bin/env bash
# The layout, checked from the outside (issue 26): what a newcomer is promised in README.md and
# docs/design.md. Usage: layout_test.sh SOURCE_DIR BUILD_DIR. Prints every rule broken; exit 1 if any.
set -uo pipefail
src=$1 build=$2
cd "$src" || exit 2
fail=0
broken() { echo "layout: $*" >&2; fail=1; }

[ -e wip ] && broken "wip/ is back: notes go into issues, tools into tools/"
for f in LICENSE CHANGELOG.md CONTRIBUTING.md docs/topologies.md docs/scenarios.md \
         docs/distributed.md docs/security.md docs/browser.md docs/containers.md docs/paper.md \
         docs/performance.md docs/design.md; do
  [ -s "$f" ] || broken "$f is missing or empty"
done
lines=$(wc -l < README.md)
[ "$lines" -le 250 ] || broken "README.md has $lines lines (at most 250: guides live in docs/)"

# Topic names are spelled in one source file only.
spelled=$(grep -rlE '"wingman/(sample|record|status|control|consumed)' --include='*.cpp' \
            --include='*.h' --include='*.js' . | grep -vE '^\./(build[^/]*|tests|node_modules)/' | sort)
[ "$spelled" = "./protocol/src/topics.cpp" ] ||
  broken "topic names spelled outside protocol/src/topics.cpp: $(echo "$spelled" | tr '\n' ' ')"

# No source file outside tests/ over 700 lines.
while read -r n f; do
  [ "$f" = total ] && continue
  [ "$n" -le 700 ] || broken "$f has $n lines (at most 700: split it by concern)"
done < <(find . \( -path './build*' -o -path ./tests -o -name node_modules \) -prune -o \
              \( -name '*.cpp' -o -name '*.h' -o -name '*.js' \) -print | xargs wc -l)

# The security library needs no Fast DDS symbol (it is linked and tested without DDS).
lib=$build/security/libwingman_security.a
if [ ! -f "$lib" ]; then
  broken "$lib not built"
elif nm -C --undefined-only "$lib" | grep -qiE 'eprosima|fastdds|fastrtps'; then
  broken "$lib needs Fast DDS symbols: $(nm -C --undefined-only "$lib" | grep -iE 'eprosima' | head -3)"
fi

# CLI11 is bound only in cli/ and the two mains.
cli11=$(grep -rl 'CLI/CLI.hpp' --include='*.cpp' --include='*.h' . |
        grep -vE '^\./(build[^/]*|tests|bench)/|^\./cli/|^\./agents/src/agent_main.cpp$|^\./monitor/src/monitor_main.cpp$')
[ -z "$cli11" ] || broken "CLI11 included outside cli/ and the mains: $(echo "$cli11" | tr '\n' ' ')"

# Comments point at the performance doc by anchor, not at the old journal.
stale=$(grep -rln 'BENCHMARKS' --include='*.cpp' --include='*.h' --include='*.sh' --include='*.txt' . |
        grep -vE '^\./(build[^/]*|node_modules)/|^\./tests/layout_test.sh$')
[ -z "$stale" ] || broken "BENCHMARKS.md cited in: $(echo "$stale" | tr '\n' ' ')"

[ "$fail" = 0 ] && echo "layout: every rule holds"
exit "$fail"
