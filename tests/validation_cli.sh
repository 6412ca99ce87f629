#!/usr/bin/env bash
# One bake, one render and one atlas with --validation: the layer is on, every message it
# reports is printed on stderr, and an error would make the exit status 3 (docs/CLI.md). A
# clean run exits 0 with no validation line.
# Usage: bash tests/validation_cli.sh CLI_PATH SOURCE_DIR
set -uo pipefail
CLI=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
status=0
check() {  # name, command...
  local name=$1; shift
  "$@" >"$TMP/out" 2>"$TMP/err"
  local rc=$?
  if [ $rc -ne 0 ] || grep -q "Vulkan validation" "$TMP/err"; then
    echo "FAIL: $name: exit $rc"; head -5 "$TMP/err"; status=1
  else
    echo "ok: $name"
  fi
}
check bake "$CLI" --validation --quiet bake -o "$TMP/bake" --res 32 --element-texels 16 --hemicube 16 --bounces 1
check render "$CLI" --validation --quiet render "$TMP/bake" -o "$TMP/r.png" --size 64x48
check atlas "$CLI" --validation --quiet atlas cornell -o "$TMP/c.obj" --res 256
exit $status
