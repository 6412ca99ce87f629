#!/usr/bin/env bash
# End-to-end bakes of stress scenes, two binaries alternating (the machine is shared: compare the
# two columns of one run only). Usage:
#   tools/bench-bake-stress.sh [--repeat N] [--res R] [--lights FILE] BIN_A BIN_B MESH...
# BIN_B may be "-" to run BIN_A alone. Per mesh and binary: the median wall time of N runs
# (`radatlas bake MESH --lights FILE --res R --json`, defaults otherwise), the stage seconds of
# the median run, texels gathered, rays, peak RSS (/usr/bin/time -v) and the 1-minute load
# average before and after each run. Prints a Markdown table. Without --lights: one directional
# light (a sun) written to a temporary file. Make stress meshes with build/release/make-stress
# (docs/BENCHMARKS.md says which).
set -euo pipefail
repeat=3; res=4096; lights=""
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat=$2; shift 2 ;;
    --res) res=$2; shift 2 ;;
    --lights) lights=$2; shift 2 ;;
    *) break ;;
  esac
done
[ $# -ge 3 ] || { echo "usage: bench-bake-stress.sh [--repeat N] [--res R] [--lights FILE] BIN_A BIN_B MESH..." >&2; exit 2; }
a=$1; b=$2; shift 2
tmp=$(mktemp -d /tmp/bench-bake-stress.XXXXXX)
if [ -z "$lights" ]; then
  lights=$tmp/sun.json
  echo '{"lights":[{"type": "directional", "direction": [0.3, -1, 0.2], "intensity": 2.5}]}' > "$lights"
fi
bins=("$a"); [ "$b" != "-" ] && bins+=("$b")
load() { cut -d' ' -f1 /proc/loadavg; }
echo "# $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), --res $res, $repeat run(s) each, alternating"
echo
echo "| mesh | binary | triangles | gathered | rays | atlas s | radiosity s | lightmap s | write s | wall s (median; all) | peak RSS MiB | load before/after |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---|"
for mesh in "$@"; do
  for r in $(seq 1 "$repeat"); do
    for k in "${!bins[@]}"; do
      out=$tmp/out-$k; rm -rf "$out"
      l0=$(load)
      /usr/bin/time -v "${bins[$k]}" bake "$mesh" --lights "$lights" --res "$res" -o "$out" --json \
        > "$tmp/run-$k-$r.json" 2> "$tmp/time-$k-$r.txt"
      echo "$l0 $(load)" > "$tmp/load-$k-$r.txt"
    done
  done
  for k in "${!bins[@]}"; do
    python3 - "$tmp" "$k" "$repeat" "$mesh" "${bins[$k]}" <<'PY'
import json, re, sys, statistics, os
tmp, k, n, mesh, binary = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
runs = []
for r in range(1, n + 1):
    d = json.load(open(f"{tmp}/run-{k}-{r}.json"))
    t = open(f"{tmp}/time-{k}-{r}.txt").read()
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1)) / 1024
    runs.append((d["seconds"]["total"], d, rss, open(f"{tmp}/load-{k}-{r}.txt").read().split()))
runs.sort(key=lambda x: x[0])
wall, d, rss, ld = runs[len(runs) // 2]
s = d["seconds"]; l = d["lightmap"]
write = s["total"] - sum(s[x] for x in ("import", "prepare", "atlas", "radiosity", "lightmap"))
alls = ", ".join(f"{x[0]:.1f}" for x in sorted(runs, key=lambda x: x[0]))
print(f"| {os.path.basename(mesh)} | {binary} | {d['triangles']['output'] if isinstance(d['triangles'], dict) else d['triangles']} | "
      f"{l['gathered']:,} | {l['rays']/1e6:.0f}M | {s['atlas']:.1f} | {s['radiosity']:.1f} | {s['lightmap']:.1f} | {write:.1f} | "
      f"**{wall:.1f}** ({alls}) | {max(x[2] for x in runs):.0f} | {ld[0]} / {ld[1]} |")
PY
  done
done
rm -rf "$tmp"
