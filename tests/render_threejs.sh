#!/usr/bin/env bash
# three.js comparison (issues 5 and 10): bakes a small Cornell box with a second light group (a
# point lamp, group "lamp", beside the ceiling light's "default"), renders it with `radatlas render`
# and with three.js (tools/threejs: GLTFLoader, MOZ_lightmap, the groups of extras.radatlas) in
# headless Chromium at the same camera, four ways: MOZ_lightmap alone (the mix at weight 1) against
# the default render, each group alone, and both groups mixed by three.js from the materials'
# extras against `--weights default=0.5,lamp=2`. Each pair must differ by a mean absolute RGB
# difference of at most 2 (of 255) with at most 1% of pixels off by more than 8 (docs/LIGHTMAPS.md
# explains the bound). glTF-Validator must report 0 errors and 0 warnings on the bake's scene.glb.
# Then the same for a multi-page bake (--texels-per-unit with --max-res 64: several pages, each
# primitive pointing at its page's images): MOZ_lightmap alone and the mixed groups.
# Needs: apt-get install chromium; (cd tools/threejs && npm ci); (cd tools/gltf && npm ci).
# Usage: bash tests/render_threejs.sh CLI_PATH SOURCE_DIR
set -euo pipefail
CLI=$1
SRC=$2
TJS=$SRC/tools/threejs
if ! command -v chromium > /dev/null; then
  echo "FAIL: chromium is not installed (apt-get install chromium)"
  exit 1
fi
if [ ! -f "$TJS/node_modules/three/build/three.module.js" ]; then
  echo "FAIL: three.js is not installed (cd tools/threejs && npm ci)"
  exit 1
fi
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# The lamp sits low in the front left of the box: its light is much brighter than the ceiling
# light's near it, so the GLB's 8-bit images must keep a range well above 1 (normalised by the
# maximum, the scale in the intensity) for the comparison to pass.
cat > "$TMP/lamp.json" <<'JSON'
{"lights": [{"type": "point", "name": "lamp", "position": [0.42, 0.12, 0.15], "color": [0.4, 0.6, 1.0],
             "intensity": 0.2, "group": "lamp"}]}
JSON
"$CLI" --quiet bake -o "$TMP/bake" --lights "$TMP/lamp.json" --res 64 --element-texels 16 --hemicube 32 --bounces 4
# The Cornell box is 0.55 units across: 90 texels per unit (a wall: 50 texels) need 7 pages of 64^2.
"$CLI" --quiet bake -o "$TMP/pages" --lights "$TMP/lamp.json" --texels-per-unit 90 --max-res 64 \
  --element-texels 16 --hemicube 32 --bounces 4
pages=$(node -e 'console.log(JSON.parse(require("fs").readFileSync(process.argv[1], "utf8")).atlas.pages)' \
  "$TMP/pages/bake.json")
echo "multi-page bake: $pages pages"
[ "$pages" -ge 2 ] || { echo "FAIL: the multi-page bake has $pages page(s)"; exit 1; }
# Khronos glTF-Validator on the bakes' scene.glb (installed by `cd tools/gltf && npm ci`).
if [ -d "$SRC/tools/gltf/node_modules/gltf-validator" ]; then
  for b in bake pages; do
    node "$SRC/tools/validate-gltf.js" "$TMP/$b/scene.glb" | tee "$TMP/validator.txt"
    grep -q ': 0 errors, 0 warnings' "$TMP/validator.txt" || { echo "FAIL: glTF-Validator reports errors or warnings"; exit 1; }
  done
else
  echo "note: tools/gltf not installed, glTF-Validator not run"
fi

status=0
# compare NAME RADATLAS_WEIGHTS THREE_WEIGHTS [BAKE]: renders both and compares them.
compare() {
  local name=$1 ours=$2 three=$3 bake=${4:-bake}
  "$CLI" --json render "$TMP/$bake" -o "$TMP/ours-$name.png" --size 160x160 ${ours:+--weights "$ours"} > "$TMP/render.json"
  local query
  query=$(node -e '
    const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
    const c = r.camera;
    console.log(`glb=file://${process.argv[2]}&w=${r.width}&h=${r.height}&eye=${c.eye.join(",")}` +
                `&target=${c.target.join(",")}&up=${c.up.join(",")}&fov=${c.verticalFovDegrees}` +
                (process.argv[3] ? `&weights=${process.argv[3]}` : ""));
  ' "$TMP/render.json" "$TMP/$bake/scene.glb" "$three")
  # Software WebGL (SwiftShader); file:// modules and fetches need --allow-file-access-from-files.
  # Chromium dumps the page when its virtual-time budget runs out, which on a loaded machine can come
  # before the render ("pending", see docs/LIGHTMAPS.md): then it is asked again, at most 3 times.
  local try
  for try in 1 2 3; do
    timeout 120 chromium --headless --no-sandbox --disable-gpu --user-data-dir="$TMP/chromium-$name-$try" \
      --enable-unsafe-swiftshader --use-angle=swiftshader --allow-file-access-from-files \
      --window-size=160,160 --virtual-time-budget=600000 \
      --dump-dom "file://$TJS/index.html?$query" > "$TMP/dom.html" 2> "$TMP/chromium.log" || {
      echo "FAIL: $name: chromium exited with $?"; tail -5 "$TMP/chromium.log"; status=1; return; }
    grep -q 'id="out">pending<' "$TMP/dom.html" || break
    echo "note: $name: the page was dumped before it rendered (try $try)"
  done
  node -e '
    const fs = require("fs");
    const m = /id="out">([^<]*)</.exec(fs.readFileSync(process.argv[1], "utf8"));
    if (!m || !m[1].startsWith("data:image/png;base64,")) {
      console.error("FAIL: three.js page gave: " + (m ? m[1].slice(0, 200) : "no #out element"));
      process.exit(1);
    }
    fs.writeFileSync(process.argv[2], Buffer.from(m[1].slice(22), "base64"));
  ' "$TMP/dom.html" "$TMP/three-$name.png" || { status=1; return; }
  if [ -n "${RADATLAS_KEEP_THREEJS:-}" ]; then cp "$TMP/ours-$name.png" "$TMP/three-$name.png" "$RADATLAS_KEEP_THREEJS/"; fi
  echo -n "$name: "
  node "$TJS/compare.mjs" "$TMP/ours-$name.png" "$TMP/three-$name.png" 2 0.01 || { echo "FAIL: $name differs"; status=1; }
}
compare moz "" ""                                       # MOZ_lightmap alone: the mix at weight 1
compare default "default=1,lamp=0" "default:1,lamp:0"   # each group alone, from the extras
compare lamp "default=0,lamp=1" "default:0,lamp:1"
compare mix "default=0.5,lamp=2" "default:0.5,lamp:2"   # both, mixed by three.js
compare pages-moz "" "" pages                           # multi-page: each primitive its page's mix
compare pages-mix "default=0.5,lamp=2" "default:0.5,lamp:2" pages
# The groups differ enough that a viewer showing the wrong one would fail: the lamp alone is
# not the ceiling light alone.
if node "$TJS/compare.mjs" "$TMP/ours-default.png" "$TMP/ours-lamp.png" 2 0.01 > /dev/null; then
  echo "FAIL: the two light groups render alike; the test cannot tell them apart"; status=1
fi
if [ $status = 0 ]; then echo "6 passed, 0 failed"; else echo "some failed"; fi
exit $status
