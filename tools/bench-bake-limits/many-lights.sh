#!/usr/bin/env bash
# Many lights: bakes the built-in Cornell box at --res RES (default 64) with N point lights of
# total power 60 W (N = 1 100 1000 10000 unless given) spread on a fixed lattice under the ceiling,
# and prints per N the wall seconds, peak RSS (/usr/bin/time -v) and the lightmap's shadow rays,
# with the load average. docs/BENCHMARKS.md, "Many lights".
#   tools/bench-bake-limits/many-lights.sh RADATLAS_CLI [N...]
set -euo pipefail
CLI=${1:?usage: many-lights.sh RADATLAS_CLI [N...]}
shift
COUNTS=("$@")
[ ${#COUNTS[@]} -eq 0 ] && COUNTS=(1 100 1000 10000)
RES=${RES:-64}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%8s %10s %12s %14s\n' lights seconds "peak MiB" "lightmap rays"
for n in "${COUNTS[@]}"; do
  python3 - "$n" >"$WORK/lights.json" <<'PY'
import json, math, sys
n = int(sys.argv[1])
lights = []
for i in range(n):
    a, b, c = (0.6180339887 * i) % 1, (0.4142135624 * i) % 1, (0.7320508076 * i) % 1
    lights.append({"type": "point", "position": [0.05 + 0.45 * a, 0.36 + 0.15 * b, 0.05 + 0.45 * c],
                   "power": 60.0 / n})
print(json.dumps({"lights": lights}))
PY
  /usr/bin/time -v "$CLI" --quiet --json bake cornell -o "$WORK/bake" --res "$RES" --lights "$WORK/lights.json" \
    >"$WORK/out.json" 2>"$WORK/time"
  secs=$(grep -E 'Elapsed \(wall' "$WORK/time" | awk -F': ' '{print $2}' | awk -F: '{ if (NF == 3) print $1 * 3600 + $2 * 60 + $3; else print $1 * 60 + $2 }')
  rss=$(grep 'Maximum resident' "$WORK/time" | awk '{print $NF}')
  rays=$(python3 -c 'import json,sys; print(int(json.load(open(sys.argv[1]))["lightmap"]["rays"]))' "$WORK/out.json")
  printf '%8s %10.2f %12.0f %14s\n' "$n" "$secs" "$((rss / 1024))" "$rays"
done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
