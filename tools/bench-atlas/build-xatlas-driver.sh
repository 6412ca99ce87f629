#!/bin/sh
# Builds tools/bench-atlas/xatlas_driver.cpp against an xatlas source folder (github jpcy/xatlas,
# source/xatlas: xatlas.cpp, xatlas.h; not vendored here), the way REFERENCE.md built xatlas (-O2).
#   tools/bench-atlas/build-xatlas-driver.sh XATLAS_SOURCE_DIR OUT_BINARY
set -e
if [ $# -ne 2 ] || [ ! -f "$1/xatlas.cpp" ] || [ ! -f "$1/xatlas.h" ]; then
    echo "usage: $0 XATLAS_SOURCE_DIR OUT_BINARY (the folder must hold xatlas.cpp and xatlas.h)" >&2
    exit 2
fi
here=$(dirname "$0")
exec g++ -O2 -DNDEBUG -std=c++17 -pthread -I"$1" -o "$2" "$here/xatlas_driver.cpp" "$1/xatlas.cpp"
