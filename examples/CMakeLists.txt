# A program that uses radatlas as a library, built against an installed package:
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=<radatlas prefix> && cmake --build build-example
# (tests/package.sh does exactly this against a fresh `cmake --install` of the build tree).
cmake_minimum_required(VERSION 3.25)
project(radatlas_example LANGUAGES CXX)

find_package(radatlas 0.1 REQUIRED CONFIG)

add_executable(bake_example bake_example.cpp)
target_compile_features(bake_example PRIVATE cxx_std_20)
target_link_libraries(bake_example PRIVATE radatlas::radatlas)
