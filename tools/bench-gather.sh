#!/usr/bin/env bash
# The final gather's two back ends for the indirect pass (--gather-backend cpu|gpu) on the built-in
# Cornell box at a few atlas sizes: one Markdown row each with the lightmap stage's seconds (the
# gather is most of it; bake-timings.json), the texels gathered and the rays cast, and the load
# average before and after. For docs/RADIOSITY.md ("Final gather"), not a test.
# Usage: tools/bench-gather.sh BUILD_DIR [RES...]   (default RES: 64 128)
set -euo pipefail
build=${1:?usage: bench-gather.sh BUILD_DIR [RES...]}
shift
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(64 128)
cli="$build/radatlas"
[ -x "$cli" ] || { echo "bench-gather.sh: $cli not built (cmake --build $build --target radatlas_cli)" >&2; exit 2; }
out=$(mktemp -d /tmp/bench-gather.XXXXXX)
trap 'rm -rf "$out"' EXIT
device=$("$cli" devices 2>/dev/null | awk '$4 == "*" { $1 = $3 = $4 = ""; print }' | sed 's/^ *//' || true)
echo "# $(date -u +%FT%TZ), $(nproc) cores, device: ${device:-?}"
echo "| res | backend | lightmap s | of which GPU submissions s | total s | gathered | interpolated | rays | load before | load after |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for res in "${sizes[@]}"; do
  for backend in cpu gpu; do
    before=$(cut -d' ' -f1-3 /proc/loadavg)
    "$cli" bake cornell -o "$out/$res-$backend" --res "$res" --gather-backend "$backend" --json > "$out/j.json"
    after=$(cut -d' ' -f1-3 /proc/loadavg)
    python3 - "$out/j.json" "$res" "$backend" "$before" "$after" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
l, s = j["lightmap"], j["seconds"]
print(f"| {sys.argv[2]} | {l['backend']} | {s['lightmap']:.2f} | {l['gpuSeconds']:.2f} | {s['total']:.2f} | {l['gathered']} | "
      f"{l['interpolated']} | {l['rays']:.3g} | {sys.argv[4]} | {sys.argv[5]} |")
PY
  done
done
