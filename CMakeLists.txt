cmake_minimum_required(VERSION 3.25)
project(radatlas VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RADATLAS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RADATLAS_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(RADATLAS_SANITIZE "Build with ASan+UBSan" OFF)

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
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_compile_options(-Wall -Wno-missing-field-initializers)

# ---------------------------------------------------------------- shaders
# Every shaders/*.{comp,vert,frag,geom} is compiled to SPIR-V at build time and embedded in the
# library; nothing is looked up at run time. radatlas::shaders::get("name.comp") returns the words.
file(GLOB RADATLAS_SHADER_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/shaders/*.comp ${CMAKE_SOURCE_DIR}/shaders/*.vert
     ${CMAKE_SOURCE_DIR}/shaders/*.frag ${CMAKE_SOURCE_DIR}/shaders/*.geom)
file(GLOB RADATLAS_SHADER_INCLUDES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.glsl)
set(RADATLAS_SPV_DIR ${CMAKE_BINARY_DIR}/spv)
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
set(RADATLAS_SHADERS_CPP ${CMAKE_BINARY_DIR}/generated/shaders_embedded.cpp)
add_custom_command(OUTPUT ${RADATLAS_SHADERS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${RADATLAS_SHADERS_CPP} "-DSPV=${RADATLAS_SPV_FILES}"
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_spirv.cmake
  DEPENDS ${RADATLAS_SPV_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_spirv.cmake
  COMMENT "Embedding SPIR-V" VERBATIM)

# ---------------------------------------------------------------- library
# One static library per pipeline stage so that a stage builds and tests on its own;
# data flows one way: io -> mesh -> atlas -> radiosity -> lightmap -> render, and the bake layer on top.
function(radatlas_stage name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT srcs AND NOT ARGN)
    # A stage folder without sources yet still gets a target, so the tree configures.
    set(srcs ${CMAKE_BINARY_DIR}/generated/empty_${name}.cpp)
    file(WRITE ${srcs} "// stage ${name} has no sources yet\n")
  endif()
  add_library(radatlas_${name} STATIC ${srcs} ${ARGN})
  target_include_directories(radatlas_${name} PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_compile_definitions(radatlas_${name} PUBLIC RADATLAS_VERSION="${PROJECT_VERSION}" GLM_FORCE_XYZW_ONLY)
  target_link_libraries(radatlas_${name} PUBLIC glm::glm Threads::Threads)
endfunction()

radatlas_stage(core)
radatlas_stage(io)
target_link_libraries(radatlas_io PUBLIC radatlas_core PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB nlohmann_json::nlohmann_json)
radatlas_stage(mesh)
target_link_libraries(radatlas_mesh PUBLIC radatlas_core PRIVATE OpenMeshCore)
radatlas_stage(gpu ${RADATLAS_SHADERS_CPP})
target_link_libraries(radatlas_gpu PUBLIC radatlas_core Vulkan::Vulkan)
radatlas_stage(atlas)
target_link_libraries(radatlas_atlas PUBLIC radatlas_mesh radatlas_gpu PRIVATE Eigen3::Eigen PkgConfig::STB)
radatlas_stage(radiosity)
target_link_libraries(radatlas_radiosity PUBLIC radatlas_mesh radatlas_gpu PRIVATE embree nlohmann_json::nlohmann_json)
radatlas_stage(lightmap)
target_link_libraries(radatlas_lightmap PUBLIC radatlas_atlas radatlas_radiosity radatlas_gpu PRIVATE OpenEXR::OpenEXR PkgConfig::STB)
radatlas_stage(render)
target_link_libraries(radatlas_render PUBLIC radatlas_lightmap radatlas_gpu PRIVATE PkgConfig::STB)
# The bake layer: the whole pipeline and the bake directory, on top of every stage.
radatlas_stage(bake)
target_link_libraries(radatlas_bake PUBLIC radatlas_render radatlas_lightmap radatlas_radiosity radatlas_atlas
                      radatlas_io PRIVATE nlohmann_json::nlohmann_json)

add_library(radatlas INTERFACE)
target_link_libraries(radatlas INTERFACE radatlas_bake radatlas_render radatlas_lightmap radatlas_radiosity radatlas_atlas
                      radatlas_gpu radatlas_mesh radatlas_io radatlas_core)

file(GLOB RADATLAS_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
if(NOT RADATLAS_CLI_SOURCES)
  message(FATAL_ERROR "src/cli has no sources")
endif()
add_executable(radatlas_cli ${RADATLAS_CLI_SOURCES})
set_target_properties(radatlas_cli PROPERTIES OUTPUT_NAME radatlas)
target_include_directories(radatlas_cli PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(radatlas_cli PRIVATE radatlas CLI11::CLI11 nlohmann_json::nlohmann_json)

# ---------------------------------------------------------------- tests
if(RADATLAS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # tests/test_<stage>*.cpp become one executable per stage, test_<stage>.
  foreach(stage core io mesh gpu atlas radiosity lightmap render bake cli)
    file(GLOB tsrcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_${stage}*.cpp)
    if(tsrcs)
      add_executable(test_${stage} ${tsrcs} ${CMAKE_SOURCE_DIR}/tests/support/test_support.cpp)
      target_include_directories(test_${stage} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/tests)
      if(stage STREQUAL "cli")
        set(stage_lib radatlas)
      else()
        set(stage_lib radatlas_${stage})
      endif()
      target_link_libraries(test_${stage} PRIVATE ${stage_lib} radatlas_gpu radatlas_io GTest::gtest_main nlohmann_json::nlohmann_json
                            Eigen3::Eigen embree OpenEXR::OpenEXR TinyGLTF::TinyGLTF PkgConfig::STB)
      target_compile_definitions(test_${stage} PRIVATE
        RADATLAS_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
        RADATLAS_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
        RADATLAS_CLI_PATH="$<TARGET_FILE:radatlas_cli>")
      if(stage STREQUAL "cli")
        add_dependencies(test_${stage} radatlas_cli)
      endif()
      gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60
        PROPERTIES ENVIRONMENT "RADATLAS_VALIDATION=1;MESA_SHADER_CACHE_DISABLE=true")
    endif()
  endforeach()
  file(GLOB shtests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.sh)
  foreach(t ${shtests})
    get_filename_component(tn ${t} NAME_WE)
    add_test(NAME ${tn} COMMAND bash ${t} $<TARGET_FILE:radatlas_cli> ${CMAKE_SOURCE_DIR})
  endforeach()
endif()

if(RADATLAS_FUZZ)
  # The parsers themselves need coverage instrumentation, or libFuzzer only sees the harness.
  foreach(lib radatlas_io radatlas_core)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  endforeach()
  file(GLOB fsrcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(f ${fsrcs})
    get_filename_component(fn ${f} NAME_WE)
    add_executable(${fn} ${f})
    target_compile_options(${fn} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${fn} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_include_directories(${fn} PRIVATE ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(${fn} PRIVATE radatlas_io)
  endforeach()
  # The lights parser is one file of the radiosity stage: compiled into its target (and so
  # instrumented) rather than linking the whole stage with Embree and Vulkan.
  if(TARGET fuzz_lights)
    target_sources(fuzz_lights PRIVATE ${CMAKE_SOURCE_DIR}/src/radiosity/lights.cpp)
    target_link_libraries(fuzz_lights PRIVATE nlohmann_json::nlohmann_json)
  endif()
endif()

# ---------------------------------------------------------------- bench-pack (atlas packer)
# Synthetic chart sets through packFixed/packScaled: charts, utilization, time (tools/bench-pack).
add_executable(bench-pack ${CMAKE_SOURCE_DIR}/tools/bench-pack/bench_pack.cpp)
target_include_directories(bench-pack PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bench-pack PRIVATE radatlas_atlas)

# ---------------------------------------------------------------- bench-radiosity (radiosity owner)
# Cornell box and corpus meshes in a lit room through solveRadiosity (tools/bench-radiosity).
add_executable(bench-radiosity ${CMAKE_SOURCE_DIR}/tools/bench-radiosity/bench_radiosity.cpp)
target_include_directories(bench-radiosity PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bench-radiosity PRIVATE radatlas_radiosity radatlas_io radatlas_mesh)

# ---------------------------------------------------------------- reference estimator (issue 12)
# Independent path-traced irradiance (tools/reference: shares no code with src/radiosity), the
# bake-vs-reference comparison (tools/compare-reference) and the lit-room scene builder.
add_library(radatlas_reference STATIC ${CMAKE_SOURCE_DIR}/tools/reference/reference.cpp)
target_include_directories(radatlas_reference PUBLIC ${CMAKE_SOURCE_DIR}/tools ${CMAKE_SOURCE_DIR}/include)
target_compile_definitions(radatlas_reference PUBLIC GLM_FORCE_XYZW_ONLY)
target_link_libraries(radatlas_reference PUBLIC glm::glm Threads::Threads PRIVATE embree)
add_executable(compare-reference ${CMAKE_SOURCE_DIR}/tools/compare-reference/compare_reference.cpp)
target_link_libraries(compare-reference PRIVATE radatlas_reference radatlas_bake radatlas_io CLI11::CLI11
                      nlohmann_json::nlohmann_json)
add_executable(make-lit-room ${CMAKE_SOURCE_DIR}/tools/lit-room/make_lit_room.cpp)
target_link_libraries(make-lit-room PRIVATE radatlas_io)
if(TARGET test_radiosity)
  target_link_libraries(test_radiosity PRIVATE radatlas_reference)
endif()
