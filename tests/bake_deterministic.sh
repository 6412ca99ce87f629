#!/usr/bin/env bash
# The same bake twice gives byte-identical EXR, PNG, GLB, OBJ, vertex files and bake.json
# (bake-timings.json is the one file allowed to differ); the same render twice, the same PNG. Also
# a multi-page bake (--texels-per-unit with --max-res 64: every page's files).
# Usage: bash tests/bake_deterministic.sh CLI_PATH SOURCE_DIR
set -euo pipefail
CLI=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
for run in a b; do
  "$CLI" --quiet bake -o "$TMP/$run" --res 48 --element-texels 16 --hemicube 32 --bounces 3 --obj
  "$CLI" --quiet render "$TMP/$run" -o "$TMP/$run.png" --size 96x64
  "$CLI" --quiet render "$TMP/$run" -o "$TMP/$run-vertex.png" --size 96x64 --mode vertex
  "$CLI" --quiet bake -o "$TMP/$run-pages" --texels-per-unit 90 --max-res 64 --element-texels 16 --hemicube 32 \
    --bounces 3
  "$CLI" --quiet render "$TMP/$run-pages" -o "$TMP/$run-pages.png" --size 96x64
done
status=0
count=0
for f in "$TMP"/a/*; do
  name=$(basename "$f")
  [ "$name" = bake-timings.json ] && continue
  count=$((count + 1))
  if ! cmp -s "$f" "$TMP/b/$name"; then echo "FAIL: $name differs between two bakes"; status=1; fi
done
for f in "$TMP"/a-pages/*; do
  name=$(basename "$f")
  [ "$name" = bake-timings.json ] && continue
  count=$((count + 1))
  if ! cmp -s "$f" "$TMP/b-pages/$name"; then echo "FAIL: $name differs between two multi-page bakes"; status=1; fi
done
[ -f "$TMP/a-pages/lightmap_default_p1.exr" ] || { echo "FAIL: the multi-page bake has no page 1"; status=1; }
cmp -s "$TMP/a-pages.png" "$TMP/b-pages.png" || { echo "FAIL: multi-page renders differ"; status=1; }
for f in lightmap_default.exr lightmap_default.png scene.glb scene.obj bake.json vertex_default.bin; do
  [ -f "$TMP/a/$f" ] || { echo "FAIL: $f missing"; status=1; }
done
cmp -s "$TMP/a.png" "$TMP/b.png" || { echo "FAIL: renders differ"; status=1; }
cmp -s "$TMP/a-vertex.png" "$TMP/b-vertex.png" || { echo "FAIL: vertex renders differ"; status=1; }
if [ $status = 0 ]; then echo "$count files identical; 1 passed, 0 failed"; else echo "0 passed, 1 failed"; fi
exit $status
