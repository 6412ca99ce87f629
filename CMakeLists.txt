cmake_minimum_required(VERSION 3.25)
project(radatlas VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Built into a parent project (add_subdirectory / FetchContent), radatlas builds only its libraries by
# default: the CLI, tests and benchmarks are for radatlas's own tree (PROJECT_IS_TOP_LEVEL).
option(RADATLAS_BUILD_CLI "Build the radatlas command line" ${PROJECT_IS_TOP_LEVEL})
option(RADATLAS_BUILD_TESTS "Build the GoogleTest suite (needs the CLI)" ${PROJECT_IS_TOP_LEVEL})
option(RADATLAS_BUILD_TOOLS "Build the benchmark tools (bench-pack, bench-radiosity)" ${PROJECT_IS_TOP_LEVEL})
option(RADATLAS_INSTALL "Generate the install rules (headers, libraries, CMake package)" ${PROJECT_IS_TOP_LEVEL})
option(RADATLAS_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(RADATLAS_SANITIZE "Build with ASan+UBSan" OFF)
if(RADATLAS_BUILD_TESTS AND NOT RADATLAS_BUILD_CLI)
  message(FATAL_ERROR "RADATLAS_BUILD_TESTS needs RADATLAS_BUILD_CLI (the CLI tests run the executable)")
endif()

if(RADATLAS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Threads must come before glslang's config (see docs/ARCHITECTURE.md).
find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glm REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 CONFIG REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
if(RADATLAS_BUILD_CLI)
  find_package(CLI11 CONFIG REQUIRED)
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

# Directory-scoped: these apply to radatlas's own targets, never to a parent project's or to users of
# the package. GLM_FORCE_XYZW_ONLY is radatlas's own choice (glm vectors without the r/g/b, s/t/p
# aliases). The public headers use only x/y/z/w and compile the same without it (tests/package.sh
# builds an example without it), and it does not change the vectors' layout, so it is not part of the
# targets' interface: a user's code keeps its own GLM configuration.
add_compile_options(-Wall -Wno-missing-field-initializers)
add_compile_definitions(GLM_FORCE_XYZW_ONLY)

# ---------------------------------------------------------------- shaders
# Every shaders/*.{comp,vert,frag,geom} is compiled to SPIR-V at build time and embedded in the
# library; nothing is looked up at run time. radatlas::shaders::get("name.comp") returns the words.
file(GLOB RADATLAS_SHADER_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/shaders/*.comp ${PROJECT_SOURCE_DIR}/shaders/*.vert
     ${PROJECT_SOURCE_DIR}/shaders/*.frag ${PROJECT_SOURCE_DIR}/shaders/*.geom)
file(GLOB RADATLAS_SHADER_INCLUDES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
set(RADATLAS_SPV_DIR ${PROJECT_BINARY_DIR}/spv)
file(MAKE_DIRECTORY ${RADATLAS_SPV_DIR})
set(RADATLAS_SPV_FILES)
foreach(src ${RADATLAS_SHADER_SOURCES})
  get_filename_component(name ${src} NAME)
  set(spv ${RADATLAS_SPV_DIR}/${name}.spv)
  add_custom_command(OUTPUT ${spv}
    COMMAND Vulkan::glslangValidator --quiet --target-env vulkan1.2 -V ${src} -o ${spv}
    DEPENDS ${src} ${RADATLAS_SHADER_INCLUDES}
    COMMENT "SPIR-V ${name}" VERBATIM)
  list(APPEND RADATLAS_SPV_FILES ${spv})
endforeach()
set(RADATLAS_SHADERS_CPP ${PROJECT_BINARY_DIR}/generated/shaders_embedded.cpp)
add_custom_command(OUTPUT ${RADATLAS_SHADERS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${RADATLAS_SHADERS_CPP} "-DSPV=${RADATLAS_SPV_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
  DEPENDS ${RADATLAS_SPV_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
  COMMENT "Embedding SPIR-V" VERBATIM)

# ---------------------------------------------------------------- library
# One static library per pipeline stage so that a stage builds and tests on its own;
# data flows one way: io -> mesh -> atlas -> radiosity -> lightmap -> render, and the bake layer on top.
function(radatlas_stage name)
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT srcs AND NOT ARGN)
    # A stage folder without sources yet still gets a target, so the tree configures.
    set(srcs ${PROJECT_BINARY_DIR}/generated/empty_${name}.cpp)
    file(WRITE ${srcs} "// stage ${name} has no sources yet\n")
  endif()
  add_library(radatlas_${name} STATIC ${srcs} ${ARGN})
  add_library(radatlas::${name} ALIAS radatlas_${name})
  set_target_properties(radatlas_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(radatlas_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(radatlas_${name} PUBLIC glm::glm Threads::Threads)
  target_compile_features(radatlas_${name} PUBLIC cxx_std_20)  # the public headers are C++20
  list(APPEND RADATLAS_STAGE_TARGETS radatlas_${name})
  set(RADATLAS_STAGE_TARGETS ${RADATLAS_STAGE_TARGETS} PARENT_SCOPE)
endfunction()

include(GNUInstallDirs)

radatlas_stage(core)
target_compile_definitions(radatlas_core PRIVATE RADATLAS_VERSION="${PROJECT_VERSION}")
target_link_libraries(radatlas_core PRIVATE PkgConfig::STB)
radatlas_stage(io)
target_link_libraries(radatlas_io PUBLIC radatlas_core PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB nlohmann_json::nlohmann_json)
radatlas_stage(mesh)
target_link_libraries(radatlas_mesh PUBLIC radatlas_core PRIVATE OpenMeshCore)
radatlas_stage(gpu ${RADATLAS_SHADERS_CPP})
target_link_libraries(radatlas_gpu PUBLIC radatlas_core Vulkan::Vulkan)
radatlas_stage(atlas)
target_link_libraries(radatlas_atlas PUBLIC radatlas_mesh radatlas_gpu PRIVATE Eigen3::Eigen PkgConfig::STB)
radatlas_stage(radiosity)
target_link_libraries(radatlas_radiosity PUBLIC radatlas_mesh radatlas_gpu PRIVATE embree nlohmann_json::nlohmann_json PkgConfig::STB)
radatlas_stage(lightmap)
target_link_libraries(radatlas_lightmap PUBLIC radatlas_atlas radatlas_radiosity radatlas_gpu PRIVATE OpenEXR::OpenEXR PkgConfig::STB)
radatlas_stage(render)
target_link_libraries(radatlas_render PUBLIC radatlas_lightmap radatlas_gpu PRIVATE PkgConfig::STB)
# The bake layer: the whole pipeline and the bake directory, on top of every stage.
radatlas_stage(bake)
target_link_libraries(radatlas_bake PUBLIC radatlas_render radatlas_lightmap radatlas_radiosity radatlas_atlas
                      radatlas_io PRIVATE nlohmann_json::nlohmann_json)

# radatlas::radatlas: every stage (what find_package(radatlas) and add_subdirectory users link).
add_library(radatlas INTERFACE)
add_library(radatlas::radatlas ALIAS radatlas)
target_link_libraries(radatlas INTERFACE radatlas_bake radatlas_render radatlas_lightmap radatlas_radiosity radatlas_atlas
                      radatlas_gpu radatlas_mesh radatlas_io radatlas_core)

if(RADATLAS_BUILD_CLI)
  file(GLOB RADATLAS_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
  if(NOT RADATLAS_CLI_SOURCES)
    message(FATAL_ERROR "src/cli has no sources")
  endif()
  add_executable(radatlas_cli ${RADATLAS_CLI_SOURCES})
  set_target_properties(radatlas_cli PROPERTIES OUTPUT_NAME radatlas)
  target_include_directories(radatlas_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(radatlas_cli PRIVATE radatlas CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()

# ---------------------------------------------------------------- install / package
# cmake --install puts the headers, the stage libraries (static) and the CMake package
# (radatlasConfig.cmake, radatlasConfigVersion.cmake, radatlasTargets.cmake) under the prefix;
# find_package(radatlas) then gives radatlas::radatlas (and radatlas::<stage>). The config finds
# the libraries the static stages link privately (find_dependency), see cmake/radatlasConfig.cmake.in.
if(RADATLAS_INSTALL)
  include(CMakePackageConfigHelpers)
  set(RADATLAS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/radatlas)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/radatlas DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.h")
  install(TARGETS ${RADATLAS_STAGE_TARGETS} radatlas EXPORT radatlasTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  if(RADATLAS_BUILD_CLI)
    install(TARGETS radatlas_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
  install(EXPORT radatlasTargets NAMESPACE radatlas:: DESTINATION ${RADATLAS_CMAKE_DIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/radatlasConfig.cmake.in
    ${PROJECT_BINARY_DIR}/radatlasConfig.cmake INSTALL_DESTINATION ${RADATLAS_CMAKE_DIR})
  # 0.x: a minor version may break the API, so only the same MAJOR.MINOR is compatible.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/radatlasConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/radatlasConfig.cmake ${PROJECT_BINARY_DIR}/radatlasConfigVersion.cmake
          DESTINATION ${RADATLAS_CMAKE_DIR})
endif()

# ---------------------------------------------------------------- tests
if(RADATLAS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # tests/test_<stage>*.cpp become one executable per stage, test_<stage>.
  foreach(stage core io mesh gpu atlas radiosity lightmap render bake cli)
    file(GLOB tsrcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/test_${stage}*.cpp)
    if(tsrcs)
      add_executable(test_${stage} ${tsrcs} ${PROJECT_SOURCE_DIR}/tests/support/test_support.cpp)
      target_include_directories(test_${stage} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
      if(stage STREQUAL "cli")
        set(stage_lib radatlas)
      else()
        set(stage_lib radatlas_${stage})
      endif()
      target_link_libraries(test_${stage} PRIVATE ${stage_lib} radatlas_gpu radatlas_io GTest::gtest_main nlohmann_json::nlohmann_json
                            Eigen3::Eigen embree OpenEXR::OpenEXR TinyGLTF::TinyGLTF PkgConfig::STB)
      target_compile_definitions(test_${stage} PRIVATE
        RADATLAS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
        RADATLAS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
        RADATLAS_CLI_PATH="$<TARGET_FILE:radatlas_cli>"
        RADATLAS_VERSION="${PROJECT_VERSION}")
      if(stage STREQUAL "cli")
        add_dependencies(test_${stage} radatlas_cli)
      endif()
      gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60
        PROPERTIES ENVIRONMENT "RADATLAS_VALIDATION=1;MESA_SHADER_CACHE_DISABLE=true")
    endif()
  endforeach()
  file(GLOB shtests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*.sh)
  foreach(t ${shtests})
    get_filename_component(tn ${t} NAME_WE)
    add_test(NAME ${tn} COMMAND bash ${t} $<TARGET_FILE:radatlas_cli> ${PROJECT_SOURCE_DIR})
  endforeach()
endif()

if(RADATLAS_FUZZ)
  # The parsers themselves need coverage instrumentation, or libFuzzer only sees the harness.
  foreach(lib radatlas_io radatlas_core)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  endforeach()
  file(GLOB fsrcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(f ${fsrcs})
    get_filename_component(fn ${f} NAME_WE)
    add_executable(${fn} ${f})
    target_compile_options(${fn} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${fn} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_include_directories(${fn} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${fn} PRIVATE radatlas_io)
  endforeach()
  # The lights parser is one file of the radiosity stage: compiled into its target (and so
  # instrumented) rather than linking the whole stage with Embree and Vulkan.
  if(TARGET fuzz_lights)
    target_sources(fuzz_lights PRIVATE ${PROJECT_SOURCE_DIR}/src/radiosity/lights.cpp)
    target_link_libraries(fuzz_lights PRIVATE nlohmann_json::nlohmann_json)
  endif()
  # The bake-directory loader the same way: load.cpp and the lightmap EXR reader/writer compiled
  # in (instrumented), scene.glb through the instrumented radatlas_io; no GPU stage linked.
  if(TARGET fuzz_bake_json)
    target_sources(fuzz_bake_json PRIVATE ${PROJECT_SOURCE_DIR}/src/bake/load.cpp
                   ${PROJECT_SOURCE_DIR}/src/lightmap/files.cpp)
    target_link_libraries(fuzz_bake_json PRIVATE nlohmann_json::nlohmann_json OpenEXR::OpenEXR PkgConfig::STB)
  endif()
endif()

if(RADATLAS_BUILD_TOOLS)
# ---------------------------------------------------------------- bench-pack (atlas packer)
# Synthetic chart sets through packFixed/packScaled: charts, utilization, time (tools/bench-pack).
add_executable(bench-pack ${PROJECT_SOURCE_DIR}/tools/bench-pack/bench_pack.cpp)
target_include_directories(bench-pack PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bench-pack PRIVATE radatlas_atlas)

# ---------------------------------------------------------------- bench-radiosity (radiosity owner)
# Cornell box and corpus meshes in a lit room through solveRadiosity (tools/bench-radiosity).
add_executable(bench-radiosity ${PROJECT_SOURCE_DIR}/tools/bench-radiosity/bench_radiosity.cpp)
target_include_directories(bench-radiosity PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bench-radiosity PRIVATE radatlas_radiosity radatlas_io radatlas_mesh)
endif()

# ---------------------------------------------------------------- reference estimator (issue 12)
# Independent path-traced irradiance (tools/reference: shares no code with src/radiosity), the
# bake-vs-reference comparison (tools/compare-reference) and the lit-room scene builder. The
# library is for radatlas's own tests and tools (never installed).
if(RADATLAS_BUILD_TESTS OR RADATLAS_BUILD_TOOLS)
  add_library(radatlas_reference STATIC ${PROJECT_SOURCE_DIR}/tools/reference/reference.cpp)
  target_include_directories(radatlas_reference PUBLIC ${PROJECT_SOURCE_DIR}/tools ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(radatlas_reference PUBLIC glm::glm Threads::Threads PRIVATE embree)
  if(TARGET test_radiosity)
    target_link_libraries(test_radiosity PRIVATE radatlas_reference)
  endif()
endif()
if(RADATLAS_BUILD_TOOLS)
  if(RADATLAS_BUILD_CLI)  # compare-reference parses its options with CLI11
    add_executable(compare-reference ${PROJECT_SOURCE_DIR}/tools/compare-reference/compare_reference.cpp)
    target_link_libraries(compare-reference PRIVATE radatlas_reference radatlas_bake radatlas_io CLI11::CLI11
                          nlohmann_json::nlohmann_json)
  endif()
  add_executable(make-lit-room ${PROJECT_SOURCE_DIR}/tools/lit-room/make_lit_room.cpp)
  target_link_libraries(make-lit-room PRIVATE radatlas_io)
endif()
