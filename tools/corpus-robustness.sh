#!/usr/bin/env bash
# Runs `radatlas info FILE` on every file of a corpus (default ../shared/corpus: meshes, scenes,
# invalid) and on damaged copies of each (truncated at several offsets, random bytes changed with
# a fixed seed), and checks that every run ends with exit status 0, or 2 with exactly one line on
# stderr: no signal, no other status, no hang (each run is limited by `timeout`).
# With --bake, every one of those inputs is also baked (`bake --res 64`, quick radiosity options),
# once without and once with a lights file (a point light and a sun in its own group), and each
# bake that succeeds is rendered (`render OUTDIR --size 64x64`). These must end with exit 0, 2 or 3
# (2 and 3 with one line on stderr: no signal, no hang); a bake or render that fails must leave no
# output (no directory, no file, no temporary beside it), and a bake that succeeds a complete
# directory (bake.json, written last).
#   tools/corpus-robustness.sh RADATLAS_CLI [CORPUS_DIR] [--quick] [--bake]
# MATCH=REGEX keeps only the corpus files whose path matches (a subset); LIMIT=SECONDS per run.
# Prints one line per failure and a summary; exits 1 when anything failed.
set -uo pipefail
CLI=${1:?usage: corpus-robustness.sh RADATLAS_CLI [CORPUS_DIR] [--quick] [--bake]}
CORPUS=$(cd "$(dirname "$0")/../.." && pwd)/shared/corpus
[ $# -ge 2 ] && [[ "$2" != --* ]] && CORPUS=$2
QUICK=0 BAKE=0
for a in "$@"; do
  [ "$a" = "--quick" ] && QUICK=1
  [ "$a" = "--bake" ] && BAKE=1
done
MATCH=${MATCH:-}
[ -x "$CLI" ] || { echo "corpus-robustness: $CLI is not executable" >&2; exit 2; }
[ -d "$CORPUS" ] || { echo "corpus-robustness: no corpus at $CORPUS" >&2; exit 2; }
LIMIT=${LIMIT:-120}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
RANDOM=20030901   # seeded: the same damaged copies every run

runs=0 ok=0 refused=0 failed=0
bakes=0 baked=0 bakeRefused=0 bakeErrors=0 renders=0 rendered=0
cat >"$WORK/lights.json" <<'JSON'
{"lights": [{"type": "point", "position": [0, 1, 0], "power": 10},
            {"type": "directional", "direction": [-0.3, -1, -0.2], "intensity": 2, "group": "sun"}]}
JSON

fail() {  # fail LABEL WHY
  failed=$((failed + 1))
  echo "FAIL $1: $2: $(head -c 300 "$WORK/err" | tr '\n' '|')"
}

why() {  # why RC LINES: a failing status in words
  if [ "$1" -eq 124 ] || [ "$1" -eq 137 ]; then echo "hang (over ${LIMIT}s)"
  elif [ "$1" -gt 128 ]; then echo "signal $(($1 - 128))"
  else echo "exit $1 with $2 stderr lines"; fi
}

# leftover DIR NAME: a temporary that a command left beside its output NAME in DIR, if any.
leftover() { find "$1" -maxdepth 1 \( -name ".$2.tmp*" -o -name "$2.tmp*" \) 2>/dev/null | head -1; }

bakeAndRender() {  # bakeAndRender FILE LABEL
  local f=$1 label=$2 out=$WORK/out.bake png=$WORK/out.png rc lines lights tag
  for lights in "" "$WORK/lights.json"; do
    tag=${lights:+ (lights)}
    rm -rf "$out" "$png"
    timeout -k 5 "$LIMIT" "$CLI" --quiet bake "$f" -o "$out" --res 64 --hemicube 16 --bounces 2 --gather-rays 16 \
      ${lights:+--lights "$lights"} >/dev/null 2>"$WORK/err"
    rc=$?
    bakes=$((bakes + 1))
    lines=$(wc -l <"$WORK/err")
    if [ $rc -eq 0 ]; then
      [ -f "$out/bake.json" ] || { fail "$label bake$tag" "exit 0 without bake.json"; continue; }
      [ -z "$(leftover "$WORK" out.bake)" ] || { fail "$label bake$tag" "exit 0 left a temporary"; continue; }
      baked=$((baked + 1))
    elif { [ $rc -eq 2 ] || [ $rc -eq 3 ]; } && [ "$lines" -eq 1 ]; then
      bakeRefused=$((bakeRefused + 1))
      [ $rc -eq 3 ] && bakeErrors=$((bakeErrors + 1))
      if [ -e "$out" ] || [ -n "$(leftover "$WORK" out.bake)" ]; then fail "$label bake$tag" "exit $rc left output"; fi
      continue
    else
      fail "$label bake$tag" "$(why $rc "$lines")"
      continue
    fi
    timeout -k 5 "$LIMIT" "$CLI" --quiet render "$out" -o "$png" --size 64x64 >/dev/null 2>"$WORK/err"
    rc=$?
    renders=$((renders + 1))
    lines=$(wc -l <"$WORK/err")
    if [ $rc -eq 0 ] && [ -s "$png" ]; then
      rendered=$((rendered + 1))
    elif { [ $rc -eq 2 ] || [ $rc -eq 3 ]; } && [ "$lines" -eq 1 ]; then
      if [ -e "$png" ] || [ -n "$(leftover "$WORK" out.png)" ]; then fail "$label render$tag" "exit $rc left output"; fi
    else
      fail "$label render$tag" "$(why $rc "$lines")"
    fi
  done
}

check() {  # check FILE LABEL
  local f=$1 label=$2 rc lines
  timeout -k 5 "$LIMIT" "$CLI" --quiet info "$f" >"$WORK/out" 2>"$WORK/err"
  rc=$?
  runs=$((runs + 1))
  lines=$(wc -l <"$WORK/err")
  if [ $rc -eq 0 ]; then
    ok=$((ok + 1))
  elif [ $rc -eq 2 ] && [ "$lines" -eq 1 ]; then
    refused=$((refused + 1))
  else
    fail "$label" "$(why $rc "$lines")"
  fi
  [ $BAKE = 1 ] && bakeAndRender "$f" "$label"
}

damage() {  # damage SRC DIR: writes damaged copies of SRC into DIR (same name, one at a time)
  local src=$1 dir=$2 name size cut k n off
  name=$(basename "$src")
  size=$(stat -c %s "$src")
  local cuts=(0 1 $((size / 7)) $((size / 3)) $((size / 2)) $((size * 5 / 6)) $((size - 1)))
  local muts=4
  [ $QUICK = 1 ] && cuts=(1 $((size / 2)) $((size - 1))) && muts=1
  for cut in "${cuts[@]}"; do
    [ "$cut" -lt 0 ] || [ "$cut" -ge "$size" ] && continue
    head -c "$cut" "$src" >"$dir/$name"
    check "$dir/$name" "$src truncated at $cut"
  done
  [ "$size" -eq 0 ] && return
  for ((k = 0; k < muts; k++)); do
    cp "$src" "$dir/$name"
    for ((n = 0; n < 8; n++)); do
      off=$(( (RANDOM * 32768 + RANDOM) % size ))
      printf "\\$(printf %03o $((RANDOM % 256)))" | dd of="$dir/$name" bs=1 seek="$off" conv=notrunc status=none
    done
    check "$dir/$name" "$src mutation $k"
  done
}

while IFS= read -r -d '' f; do
  [ -n "$MATCH" ] && ! [[ "$f" =~ $MATCH ]] && continue
  check "$f" "$f"
  # The damaged copy sits in a directory that links the original's siblings, so an OBJ still
  # finds its MTL and textures.
  d=$WORK/copy
  rm -rf "$d" && mkdir -p "$d"
  for s in "$(dirname "$f")"/*; do ln -s "$s" "$d/$(basename "$s")"; done
  rm -f "$d/$(basename "$f")"
  damage "$f" "$d"
done < <(find "$CORPUS"/meshes "$CORPUS"/scenes "$CORPUS"/invalid -type f -print0 2>/dev/null | sort -z)

echo "corpus-robustness: $runs runs: $ok imported, $refused refused with a one-line error, $failed failed"
if [ $BAKE = 1 ]; then
  echo "corpus-robustness: $bakes bakes: $baked baked, $bakeRefused refused with a one-line error ($bakeErrors of them exit 3);" \
    "$renders renders of the baked: $rendered rendered"
fi
[ $failed -eq 0 ]
