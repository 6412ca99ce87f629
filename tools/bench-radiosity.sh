#!/usr/bin/env bash
# Runs bench-radiosity on the Cornell box (at three element sizes, to show how the cost grows with
# the element count) and on corpus meshes in a lit room; prints a Markdown table for
# docs/BENCHMARKS.md (Radiosity). Usage: tools/bench-radiosity.sh BUILD_DIR [CORPUS_DIR]
# BENCH_LARGE=1 adds the ~100k-triangle scene (minutes on lavapipe).
# Then the end-to-end part: `radatlas bake` at default settings and compare-reference (the
# independent path tracer, tools/reference) on the built-in Cornell box, the same box from
# tools/scenes/cornell-box.obj, and the lit room of tools/lit-room (make-lit-room; the detailed
# object is CORPUS_DIR/armadillo.off, else bunny00.off, else procedural; when the room is refused at
# defaults, a second row with --element-budget BENCH_ROOM_BUDGET (200000)): one table row each with the
# seconds per stage (bake-timings.json), peak RSS (/usr/bin/time -v), elements, the whole-image
# relative RMSE against the reference, the worst region, and the load average before/after.
# BENCH_STAGE=0 skips the bench-radiosity rows, BENCH_COMPARE=0 the end-to-end rows;
# BENCH_SPP (256), BENCH_SIZE (256), BENCH_OUT (a fresh mktemp -d) set the comparison; BENCH_SCENES
# picks rows (default "cornell-builtin cornell-obj room"; the room with its budget fallback took 18 min
# under load on 2 cores with today's radiosity).
set -euo pipefail
build=${1:?usage: bench-radiosity.sh BUILD_DIR [CORPUS_DIR]}
corpus=${2:-/work/shared/corpus/meshes}
bench="$build/bench-radiosity"
echo "# $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
if [ "${BENCH_STAGE:-1}" != 0 ]; then
[ -x "$bench" ] || { echo "bench-radiosity.sh: $bench not built (cmake --build $build --target bench-radiosity)" >&2; exit 2; }
"$bench" --header --label "cornell (defaults)" --report
"$bench" --label "cornell, no refinement" --refine 0
"$bench" --label "cornell, gpu raster + gpu solver" --visibility gpu --solver gpu --refine 0
"$bench" --label "cornell, elements / 2" --max-element 0.06 --refine 0
"$bench" --label "cornell, elements / 4, R=64" --max-element 0.03 --refine 0 --res 64
if [ -f "$corpus/fandisk.off" ]; then
  "$bench" --label "fandisk in room (13k)" --scene "$corpus/fandisk.off" --room --refine 0 --res 64
fi
if [ -n "${BENCH_LARGE:-}" ] && [ -f "$corpus/refined_elephant.off" ]; then
  "$bench" --label "refined_elephant in room (89k)" --scene "$corpus/refined_elephant.off" --room --refine 0 --res 32 --budget 200000
fi
fi

# ---------------------------------------------------------------- end to end: bake + compare-reference
[ "${BENCH_COMPARE:-1}" != 0 ] || exit 0
cli="$build/radatlas"; cmp="$build/compare-reference"; room="$build/make-lit-room"
for x in "$cli" "$cmp" "$room"; do
  [ -x "$x" ] || { echo "bench-radiosity.sh: $x not built (cmake --build $build --target radatlas_cli compare-reference make-lit-room)" >&2; exit 2; }
done
here=$(cd "$(dirname "$0")" && pwd)
out=${BENCH_OUT:-$(mktemp -d /tmp/bench-radiosity.XXXXXX)}
mkdir -p "$out"
spp=${BENCH_SPP:-256}; size=${BENCH_SIZE:-256}
cornell_cam=0.278,0.273,-0.8,0.278,0.273,-0.799,0,1,0,39.3077
mesh_arg=(); mesh_name=procedural
for m in armadillo bunny00; do
  if [ -f "$corpus/$m.off" ]; then mesh_arg=(--mesh "$corpus/$m.off"); mesh_name=$m; break; fi
done
"$room" "$out/room.obj" --lights "$out/room-lights.json" "${mesh_arg[@]}" >&2
room_cam=$("$room" --camera)

echo
echo "End to end: radatlas bake (defaults) vs compare-reference ($spp spp, ${size}x$size, one ray per pixel); outputs in $out"
echo
echo "| scene | triangles | elements | bake s | prepare | atlas | radiosity (form factors, solve) | lightmap | write | peak RSS MiB | RMSE lum (R/G/B) | ref noise | RMSE lum noise-corrected | worst object | worst part | compare s | load before/after |"
echo "|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---|---:|---:|---|---|---:|---|"
# run LABEL NAME SCENE_ARGS... -- COMPARE_ARGS...
run() {
  local label=$1 name=$2; shift 2
  local bake_args=() cmp_args=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do bake_args+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  cmp_args=("$@")
  local dir="$out/$name" before after
  rm -rf "$dir"
  before=$(cut -d' ' -f1 /proc/loadavg)
  /usr/bin/time -v -o "$out/$name.time" "$cli" --quiet bake "${bake_args[@]}" -o "$dir" >"$out/$name.bake.log" 2>&1 ||
    { echo "| $label | bake failed: $(tail -1 "$out/$name.bake.log") |"; return 0; }
  "$cmp" "$dir" "${cmp_args[@]}" --spp "$spp" --width "$size" --height "$size" --report "$out/$name.compare.json" \
    --heatmap "$out/$name-heatmap.png" --images "$out/$name" >"$out/$name.compare.txt" 2>&1 ||
    { echo "| $label | compare failed: $(tail -1 "$out/$name.compare.txt") |"; return 0; }
  after=$(cut -d' ' -f1 /proc/loadavg)
  local rss t j
  rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.0f", $2 / 1024}' "$out/$name.time")
  t="$dir/bake-timings.json"; j="$out/$name.compare.json"
  printf '| %s | %s | %s | %.2f | %.3f | %.2f | %.2f (%.2f, %.2f) | %.2f | %.2f | %s | %.2f%% (%.2f/%.2f/%.2f) | %.2f%% | %.2f%% | %s %+.2f%% | %s %+.2f%% | %.0f | %s / %s |\n' \
    "$label" "$(jq '.mesh.triangles' "$dir/bake.json")" "$(jq '.radiosity.elements' "$dir/bake.json")" \
    "$(jq '.seconds.total' "$t")" "$(jq '.seconds.prepare' "$t")" "$(jq '.seconds.atlas' "$t")" \
    "$(jq '.seconds.radiosity' "$t")" "$(jq '.radiosity.formFactors' "$t")" "$(jq '.radiosity.solve' "$t")" \
    "$(jq '.seconds.lightmap' "$t")" "$(jq '.seconds.write' "$t")" "$rss" \
    "$(jq '.rmse.luminance * 100' "$j")" "$(jq '.rmse.rgb[0] * 100' "$j")" "$(jq '.rmse.rgb[1] * 100' "$j")" "$(jq '.rmse.rgb[2] * 100' "$j")" \
    "$(jq '.rmse.referenceNoiseLuminance * 100' "$j")" "$(jq '.rmse.noiseCorrectedLuminance * 100' "$j")" \
    "$(jq -r '.worstRegion.name' "$j")" "$(jq '.worstRegion.relative | max_by(fabs) * 100' "$j")" \
    "$(jq -r '.regionSets[1].worstRegion.name' "$j")" "$(jq '.regionSets[1].worstRegion.relative | max_by(fabs) * 100' "$j")" \
    "$(jq '.seconds' "$j")" "$before" "$after"
}
scenes=" ${BENCH_SCENES:-cornell-builtin cornell-obj room} "
names=""
if [[ $scenes == *" cornell-builtin "* ]]; then
  run "Cornell (built-in)" cornell-builtin --; names="$names cornell-builtin"
fi
if [[ $scenes == *" cornell-obj "* ]]; then
  run "Cornell (OBJ)" cornell-obj "$here/scenes/cornell-box.obj" -- --camera "$cornell_cam"; names="$names cornell-obj"
fi
if [[ $scenes == *" room "* ]]; then
  run "lit room ($mesh_name), defaults" room "$out/room.obj" --lights "$out/room-lights.json" -- \
    --lights "$out/room-lights.json" --camera "$room_cam"
  names="$names room"
fi
if [[ $scenes == *" room "* ]] && [ ! -f "$out/room/bake.json" ]; then
  # Refused at defaults (the element budget): the issue's workaround, so that it is measured too.
  budget=${BENCH_ROOM_BUDGET:-200000}
  run "lit room ($mesh_name), --element-budget $budget" room-budget "$out/room.obj" --lights "$out/room-lights.json" \
    --element-budget "$budget" -- --lights "$out/room-lights.json" --camera "$room_cam"
  names="$names room-budget"
fi
echo
for name in $names; do
  [ -f "$out/$name.compare.txt" ] || continue
  echo "### $name"; echo; sed -n '/^| region/,/^heat map/p' "$out/$name.compare.txt" | grep -v '^heat map'; echo; echo "heat map: $out/$name-heatmap.png"; echo
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
