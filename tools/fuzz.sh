#!/usr/bin/env bash
# Builds the libFuzzer targets (CMake preset `fuzz`, clang) and runs each for SECONDS seconds
# (default 20) from seed corpora made of tests/data/io. Prints one line per target (runs,
# seconds, crashes) and exits non-zero when any target crashed, leaked, timed out or ran out of
# memory. Findings are kept in build/fuzz/findings/<target>/ (crash-*, timeout-*, oom-*).
#   tools/fuzz.sh [SECONDS] [TARGET...]      e.g. tools/fuzz.sh 60 obj ply
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SECONDS_PER=${1:-20}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(obj ply off stl gltf lights bake_json)
BUILD=$ROOT/build/fuzz
JOBS=${JOBS:-2}

if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ not found (tools/install-deps.sh --with-fuzz installs it)" >&2
  exit 2
fi
cmake --preset fuzz -S "$ROOT" >/dev/null || exit 2
cmake --build "$BUILD" -j "$JOBS" --target "${TARGETS[@]/#/fuzz_}" >/dev/null || {
  echo "fuzz.sh: build failed" >&2
  exit 2
}

seeds() {  # the fixtures each parser understands
  case $1 in
    obj) echo "$ROOT"/tests/data/io/*.obj ;;
    ply) echo "$ROOT"/tests/data/io/*.ply ;;
    off) echo "$ROOT"/tests/data/io/*.off ;;
    stl) echo "$ROOT"/tests/data/io/*.stl ;;
    gltf) echo "$ROOT"/tests/data/io/*.gltf "$ROOT"/tests/data/io/*.glb ;;
    lights) echo "$ROOT"/tests/data/lights/*.json ;;
    bake_json) echo "$ROOT"/tests/data/bake/*.json ;;
  esac
}

status=0
for t in "${TARGETS[@]}"; do
  corpus=$BUILD/corpus/$t findings=$BUILD/findings/$t
  rm -rf "$findings"  # findings of earlier runs are not this run's
  mkdir -p "$corpus" "$findings"
  for s in $(seeds "$t"); do cp -f "$s" "$corpus/"; done
  log=$BUILD/fuzz_$t.log
  start=$(date +%s)
  # -max_len bounds inputs (and so the work per input); -rss_limit_mb turns a huge allocation into
  # a finding; -timeout a hang. ASan's allocator limit makes "malloc(1e12)" a report too.
  ASAN_OPTIONS=allocator_may_return_null=0:detect_leaks=1 \
    "$BUILD/fuzz_$t" "$corpus" -max_total_time="$SECONDS_PER" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb=1024 -artifact_prefix="$findings/" -print_final_stats=1 >"$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  crashes=$(ls "$findings" 2>/dev/null | grep -c -E '^(crash|leak|timeout|oom)-' || true)
  [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ] && crashes=1
  printf 'fuzz_%-9s runs %10s  seconds %4d  crashes %d\n' "$t" "${runs:-?}" "$secs" "$crashes"
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    status=1
    grep -m3 -E 'ERROR|SUMMARY|Test unit written' "$log" | sed 's/^/    /'
  fi
done
exit $status
