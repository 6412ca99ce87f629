#!/usr/bin/env bash
# Memory estimate against measured peaks: bakes each case given as "LABEL|SCENE|ARGS..." (ARGS
# passed to `radatlas bake`) under /usr/bin/time -v and prints the estimate (--json's
# memory.estimatedBytes), the measured peak RSS, their ratio, and the wall seconds, with the load
# average. docs/BENCHMARKS.md, "Memory estimate".
#   tools/bench-bake-limits/memory-estimate.sh RADATLAS_CLI "cornell 256|cornell|--res 256" ...
set -euo pipefail
CLI=${1:?usage: memory-estimate.sh RADATLAS_CLI "LABEL|SCENE|ARGS" ...}
shift
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-34s %12s %12s %7s %9s\n' case "estimate MiB" "peak MiB" ratio seconds
for c in "$@"; do
  IFS='|' read -r label scene args <<<"$c"
  # shellcheck disable=SC2086
  /usr/bin/time -v "$CLI" --quiet --json bake "$scene" -o "$WORK/bake" $args >"$WORK/out.json" 2>"$WORK/time" || {
    echo "$label: bake failed: $(tail -1 "$WORK/time")"
    continue
  }
  est=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["memory"]["estimatedBytes"])' "$WORK/out.json")
  rss=$(grep 'Maximum resident' "$WORK/time" | awk '{print $NF * 1024}')
  secs=$(grep -E 'Elapsed \(wall' "$WORK/time" | awk -F': ' '{print $2}' | awk -F: '{ if (NF == 3) print $1 * 3600 + $2 * 60 + $3; else print $1 * 60 + $2 }')
  awk -v l="$label" -v e="$est" -v r="$rss" -v s="$secs" 'BEGIN { printf "%-34s %12.0f %12.0f %7.2f %9.1f\n", l, e / 1048576, r / 1048576, e / r, s }'
  rm -rf "$WORK/bake"
done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
