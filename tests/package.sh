#!/usr/bin/env bash
# radatlas as a library others build on (issue 10):
#  1. `cmake --install` of this build tree into a clean temporary prefix puts the headers, the stage
#     libraries and the CMake package there;
#  2. examples/ (find_package(radatlas), radatlas::radatlas) configures and builds against that
#     installed package only, without GLM_FORCE_XYZW_ONLY, and its bake of the built-in Cornell box
#     at 32x32 texels writes a bake directory;
#  3. a parent project that add_subdirectory()s the source tree configures: radatlas::radatlas exists,
#     no test, benchmark or CLI target is made, no radatlas define or warning flag leaks into the
#     targets' interface, every source exists and generated ones lie in its own build tree; it builds
#     the core library (set RADATLAS_TEST_SUBDIR_BUILD=1 to build and run the example there too: a
#     full library build, several minutes).
# Usage: bash tests/package.sh CLI_PATH SOURCE_DIR   (the build tree is the CLI's directory)
set -euo pipefail
CLI=$1
SRC=$(cd "$2" && pwd)
BUILD=$(cd "$(dirname "$CLI")" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
GEN=()
command -v ninja > /dev/null && GEN=(-G Ninja)
fail() { echo "FAIL: $*"; echo "0 passed, 1 failed"; exit 1; }

# 1. Install into a prefix nothing else uses.
PREFIX=$TMP/prefix
cmake --install "$BUILD" --prefix "$PREFIX" > "$TMP/install.log" || { cat "$TMP/install.log"; fail "cmake --install"; }
for f in include/radatlas/radatlas.h include/radatlas/bake.h lib/libradatlas_bake.a lib/libradatlas_core.a \
         lib/cmake/radatlas/radatlasConfig.cmake lib/cmake/radatlas/radatlasConfigVersion.cmake \
         lib/cmake/radatlas/radatlasTargets.cmake; do
  [ -f "$PREFIX/$f" ] || fail "$f not installed"
done
if grep -rq "$SRC" "$PREFIX/lib/cmake/radatlas/"; then fail "the installed package refers to the source tree"; fi
if grep -q GLM_FORCE_XYZW_ONLY "$PREFIX/lib/cmake/radatlas/radatlasTargets.cmake"; then
  fail "GLM_FORCE_XYZW_ONLY is part of the installed targets' interface"
fi

# 2. The example, against the installed package only.
cmake -S "$SRC/examples" -B "$TMP/example" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$PREFIX" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF > "$TMP/example-config.log" 2>&1 || { cat "$TMP/example-config.log"; fail "example: configure"; }
found=$(sed -n 's/^radatlas_DIR:PATH=//p' "$TMP/example/CMakeCache.txt")
[ "$found" = "$PREFIX/lib/cmake/radatlas" ] || fail "example found radatlas in '$found', not in the temporary prefix"
cmake --build "$TMP/example" > "$TMP/example-build.log" 2>&1 || { cat "$TMP/example-build.log"; fail "example: build"; }
"$TMP/example/bake_example" -o "$TMP/bake" --res 32 || fail "example: bake"
for f in bake.json scene.glb lightmap_default.exr lightmap_default.png vertex_default.bin; do
  [ -s "$TMP/bake/$f" ] || fail "example: $f not written"
done
"$CLI" --quiet render "$TMP/bake" -o "$TMP/bake.png" --size 32x32 || fail "the CLI cannot render the example's bake"

# 3. add_subdirectory from a parent project.
mkdir -p "$TMP/parent"
cat > "$TMP/parent/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(parent LANGUAGES C CXX)
add_subdirectory("$SRC" radatlas)
foreach(t test_io test_bake test_cli bench-pack bench-radiosity compare-reference make-lit-room radatlas_reference radatlas_cli)
  if(TARGET \${t})
    message(FATAL_ERROR "add_subdirectory(radatlas) made the target \${t}")
  endif()
endforeach()
if(NOT TARGET radatlas::radatlas OR NOT TARGET radatlas::bake)
  message(FATAL_ERROR "no radatlas::radatlas / radatlas::bake target")
endif()
foreach(t radatlas_core radatlas_io radatlas_gpu radatlas_bake)
  get_target_property(defs \${t} INTERFACE_COMPILE_DEFINITIONS)
  get_target_property(opts \${t} INTERFACE_COMPILE_OPTIONS)
  if(defs OR opts)
    message(FATAL_ERROR "\${t} passes '\${defs}' '\${opts}' on to its users")
  endif()
  get_target_property(srcs \${t} SOURCES)
  foreach(s \${srcs})
    if(s MATCHES "generated")
      # Generated sources (the embedded shaders) belong in radatlas's binary dir under the parent's.
      string(FIND "\${s}" "\${CMAKE_BINARY_DIR}/radatlas/" at)
      if(NOT at EQUAL 0)
        message(FATAL_ERROR "\${t}: generated source \${s} is outside \${CMAKE_BINARY_DIR}/radatlas")
      endif()
    elseif(NOT EXISTS "\${s}")
      message(FATAL_ERROR "\${t}: source \${s} does not exist")
    endif()
  endforeach()
endforeach()
add_executable(bake_example "$SRC/examples/bake_example.cpp")
target_link_libraries(bake_example PRIVATE radatlas::radatlas)
CMAKE
cmake -S "$TMP/parent" -B "$TMP/parent-build" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release > "$TMP/parent-config.log" 2>&1 ||
  { cat "$TMP/parent-config.log"; fail "parent project: configure"; }
if [ -n "${RADATLAS_TEST_SUBDIR_BUILD:-}" ]; then
  cmake --build "$TMP/parent-build" -j "${JOBS:-2}" > "$TMP/parent-build.log" 2>&1 || { tail -30 "$TMP/parent-build.log"; fail "parent project: build"; }
  "$TMP/parent-build/bake_example" -o "$TMP/parent-bake" --res 32 || fail "parent project: bake"
  cmp -s "$TMP/bake/bake.json" "$TMP/parent-bake/bake.json" || fail "parent project's bake.json differs from the installed example's"
else
  cmake --build "$TMP/parent-build" --target radatlas_core > "$TMP/parent-build.log" 2>&1 ||
    { tail -30 "$TMP/parent-build.log"; fail "parent project: build of radatlas_core"; }
fi
echo "1 passed, 0 failed"
