# metricframe: one project, two builds.
#   native (default):  cmake -S . -B build/native -DCMAKE_BUILD_TYPE=Release
#   wasm:              emcmake cmake -S . -B build/wasm -DOPENMESH_SOURCE_DIR=<openmesh-9.0>
# scripts/build.sh runs both. Core is split into one static library per stage folder
# (core/<module>/*.cpp → mf_<module>), so a module's tests link only what they need.
cmake_minimum_required(VERSION 3.20)
project(metricframe CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MF_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MF_FUZZ "Build libFuzzer harnesses (clang only; implies MF_SANITIZE)" OFF)
option(MF_TESTS "Build the GoogleTest suites" ON)

# ---------------------------------------------------------------- dependencies
if(EMSCRIPTEN)
  set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "")
  # Debian's nlohmann_json config adds /usr/include (host libc headers) to em++: use wasm/cmake's.
  set(nlohmann_json_DIR "${CMAKE_SOURCE_DIR}/wasm/cmake" CACHE PATH "")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

if(EMSCRIPTEN)
  # OpenMesh Core from Debian's source package, compiled into this build tree.
  set(OPENMESH_SOURCE_DIR "" CACHE PATH "OpenMesh 9 source tree (apt-get source openmesh)")
  if(NOT EXISTS "${OPENMESH_SOURCE_DIR}/src/OpenMesh/Core")
    message(FATAL_ERROR "OPENMESH_SOURCE_DIR='${OPENMESH_SOURCE_DIR}' has no src/OpenMesh/Core; run scripts/setup.sh")
  endif()
  file(GLOB_RECURSE OPENMESH_CORE_SOURCES "${OPENMESH_SOURCE_DIR}/src/OpenMesh/Core/*.cc")
  add_library(OpenMeshCore STATIC ${OPENMESH_CORE_SOURCES})
  target_include_directories(OpenMeshCore SYSTEM PUBLIC "${OPENMESH_SOURCE_DIR}/src")
  target_compile_definitions(OpenMeshCore PUBLIC OM_STATIC_BUILD _USE_MATH_DEFINES)
  target_compile_options(OpenMeshCore PRIVATE -w -fexceptions)
  set_target_properties(OpenMeshCore PROPERTIES UNITY_BUILD OFF)   # third-party: compiled file by file
  set(MF_OPENMESH OpenMeshCore)
else()
  find_package(OpenMesh REQUIRED)
  set(MF_OPENMESH OpenMeshCore)
endif()

# ---------------------------------------------------------------- flags
set(MF_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(EMSCRIPTEN)
  set(MF_WASM_FLAGS -fexceptions)
  add_compile_options(-fexceptions)
  add_link_options(-fexceptions)
  # The threaded wasm build (build/wasm-threads): every object is compiled with -pthread (atomics and
  # shared memory), so it is a tree of its own; the page loads it when it is cross-origin isolated.
  option(MF_WASM_THREADS "wasm: build with pthreads (the module metricframe_wasm_threads)" OFF)
  if(MF_WASM_THREADS)
    add_compile_options(-pthread)
    add_link_options(-pthread)
  endif()
endif()
if(MF_SANITIZE OR MF_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MF_FUZZ AND NOT EMSCRIPTEN)
  # libFuzzer (scripts/fuzz.sh): on top of the sanitizers every library gets coverage instrumentation
  # (fuzzer-no-link); only the harnesses link libFuzzer's main (-fsanitize=fuzzer). The same tree
  # builds the test suites that scripts/sanitize.sh runs, so one clang build serves both.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MF_FUZZ needs clang with libFuzzer: CXX=clang++ cmake -DMF_FUZZ=ON ...")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# ---------------------------------------------------------------- core modules
# mf_module(name DEPS ...): every core/<name>/*.cpp becomes the static library mf_<name>.
function(mf_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/core/${name}/*.cpp")
  if(srcs)
    add_library(mf_${name} STATIC ${srcs})
    set(kind PUBLIC)
  else()
    add_library(mf_${name} INTERFACE)
    set(kind INTERFACE)
  endif()
  target_include_directories(mf_${name} ${kind} "${CMAKE_SOURCE_DIR}")
  target_link_libraries(mf_${name} ${kind} Eigen3::Eigen nlohmann_json::nlohmann_json ${M_DEPS})
  if(srcs)
    target_compile_options(mf_${name} PRIVATE ${MF_WARNINGS})
  endif()
endfunction()

mf_module(common)
mf_module(linalg DEPS mf_common)                # sparse Cholesky shared by the large solves
mf_module(mesh DEPS mf_common ${MF_OPENMESH})
mf_module(geometry DEPS mf_mesh)
mf_module(design DEPS mf_geometry)
mf_module(metric DEPS mf_design mf_linalg)
# GCC guards every complex product with a NaN/Inf check (C99 Annex G recovery) in front of its fast
# path; the metric's anisotropy system is complex (z = p + iq) and its Jacobi CG is that product in
# a loop. The metric's values are finite (non-finite input is refused before), so the recovery never
# applies. Measured on igea's curvature row (bench_metric --runs 3, 4 pairs side by side under load):
# 3.1–4.0 s → 2.5–3.1 s, the same final energy to 1e-16 relative. (That row still runs faster in
# wasm, 2.3 s: not explained.)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(mf_metric PRIVATE -fcx-limited-range)
endif()
mf_module(field DEPS mf_geometry mf_linalg)       # takes a Connection (core/field/connection.h) as input
mf_module(connection DEPS mf_metric mf_field)     # builds the g-connection the field stage reads
mf_module(quads DEPS mf_field)
mf_module(pipeline DEPS mf_quads mf_connection mf_design)

# ---------------------------------------------------------------- native tools
if(NOT EMSCRIPTEN)
  file(GLOB cli_srcs CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/cli/*.cpp")
  if(cli_srcs)
    add_executable(metricframe ${cli_srcs})
    target_link_libraries(metricframe PRIVATE mf_pipeline)
    target_compile_options(metricframe PRIVATE ${MF_WARNINGS})
  endif()
  file(GLOB bench_srcs CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/bench/*.cpp")
  foreach(src ${bench_srcs})
    get_filename_component(n ${src} NAME_WE)
    add_executable(${n} ${src})
    target_link_libraries(${n} PRIVATE mf_pipeline)
  endforeach()
endif()

# ---------------------------------------------------------------- wasm module
if(EMSCRIPTEN)
  add_subdirectory(wasm)
endif()

# ---------------------------------------------------------------- tests
# tests/core/<module>/*.cpp → executable test_<module> linking mf_<module>; one ctest entry per
# GoogleTest case. The same suites compile to wasm and run under node (ctest in build/wasm).
if(MF_TESTS)
  enable_testing()
  if(EMSCRIPTEN)
    set(GTEST_SRC /usr/src/googletest/googletest)
    add_library(gtest_wasm STATIC ${GTEST_SRC}/src/gtest-all.cc ${GTEST_SRC}/src/gtest_main.cc)
    target_include_directories(gtest_wasm SYSTEM PUBLIC ${GTEST_SRC}/include ${GTEST_SRC})
    set_target_properties(gtest_wasm PROPERTIES UNITY_BUILD OFF)
    set(MF_GTEST gtest_wasm)
  else()
    find_package(GTest REQUIRED)
    set(MF_GTEST GTest::gtest_main)
  endif()
  set(MF_SHARED_MESHES "${CMAKE_SOURCE_DIR}/../shared/meshes" CACHE PATH "extended test meshes (optional)")
  # The suites that also run compiled to wasm under node (the numerical core: native and wasm must
  # agree). The loaders, parsers and extraction are exercised in wasm by tests/wasm through the module.
  set(MF_WASM_TEST_MODULES linalg geometry metric connection field CACHE STRING "test suites compiled to wasm")
  # Which meshes the suites run over (tests/core/test_meshes.h): compiled once for every suite.
  # ... and the meshes built in code (tests/core/mesh_builders.h: icosphere, cylinders, grids, disks).
  add_library(mf_test_meshes STATIC "${CMAKE_SOURCE_DIR}/tests/core/test_meshes.cpp"
                                    "${CMAKE_SOURCE_DIR}/tests/core/mesh_builders.cpp")
  target_include_directories(mf_test_meshes PUBLIC "${CMAKE_SOURCE_DIR}/tests/core")
  target_link_libraries(mf_test_meshes PUBLIC mf_mesh)
  target_compile_definitions(mf_test_meshes PRIVATE
    MF_EXAMPLES_DIR="${CMAKE_SOURCE_DIR}/examples/meshes"
    MF_SHARED_MESHES_DIR="${MF_SHARED_MESHES}")
  file(GLOB test_dirs LIST_DIRECTORIES true "${CMAKE_SOURCE_DIR}/tests/core/*")
  foreach(dir ${test_dirs})
    if(IS_DIRECTORY ${dir})
      get_filename_component(module ${dir} NAME)
      file(GLOB tsrcs CONFIGURE_DEPENDS "${dir}/*.cpp")
      set(build_it FALSE)
      if(tsrcs AND TARGET mf_${module})
        set(build_it TRUE)
      endif()
      if(EMSCRIPTEN AND NOT module IN_LIST MF_WASM_TEST_MODULES)
        set(build_it FALSE)
      endif()
      if(build_it)
        add_executable(test_${module} ${tsrcs})
        target_link_libraries(test_${module} PRIVATE mf_${module} mf_test_meshes ${MF_GTEST})
        target_include_directories(test_${module} PRIVATE "${CMAKE_SOURCE_DIR}/tests/core")
        target_compile_definitions(test_${module} PRIVATE
          MF_EXAMPLES_DIR="${CMAKE_SOURCE_DIR}/examples/meshes"
          MF_SHARED_MESHES_DIR="${MF_SHARED_MESHES}")
        if(EMSCRIPTEN)
          # NODERAWFS: the test reads the real file system under node, as the native test does.
          target_link_options(test_${module} PRIVATE -sNODERAWFS=1 -sALLOW_MEMORY_GROWTH=1 -sEXIT_RUNTIME=1
            -sINITIAL_MEMORY=64MB -O2)
          if(MF_WASM_THREADS)
            # A pool as the module's (wasm/CMakeLists.txt). Emscripten's pthread worker script,
            # test_<module>.worker.js, is CommonJS: the suites go to a folder whose package.json says so.
            target_link_options(test_${module} PRIVATE -sPTHREAD_POOL_SIZE=2)
            set_target_properties(test_${module} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/suites")
            file(WRITE "${CMAKE_BINARY_DIR}/suites/package.json" "{\"type\": \"commonjs\"}\n")
          endif()
          # .cjs: package.json says "type": "module", and emscripten's node output is CommonJS.
          # --no-experimental-fetch: node 20's fetch breaks the 3.1.6 loader (TOOLCHAIN.md).
          set_target_properties(test_${module} PROPERTIES SUFFIX ".cjs")
          add_test(NAME wasm_${module} COMMAND /usr/bin/node --no-experimental-fetch $<TARGET_FILE:test_${module}>)
          set_tests_properties(wasm_${module} PROPERTIES TIMEOUT 900)
        else()
          include(GoogleTest)
          gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
        endif()
      endif()
    endif()
  endforeach()
  if(MF_FUZZ AND NOT EMSCRIPTEN)
    # tests/fuzz/<module>_<what>_fuzzer.cpp links only mf_<module> (mesh_loader_fuzzer → mf_mesh),
    # so a fuzz build compiles what it exercises and nothing more.
    file(GLOB fuzz_srcs CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/fuzz/*_fuzzer.cpp")
    foreach(src ${fuzz_srcs})
      get_filename_component(n ${src} NAME_WE)
      string(REGEX MATCH "^[a-z]+" fuzz_module ${n})
      if(NOT TARGET mf_${fuzz_module})
        message(FATAL_ERROR "${src}: no core module '${fuzz_module}' (name harnesses <module>_<what>_fuzzer.cpp)")
      endif()
      add_executable(${n} ${src})
      target_link_libraries(${n} PRIVATE mf_${fuzz_module})
      target_compile_options(${n} PRIVATE -fsanitize=fuzzer,address,undefined)
      target_link_options(${n} PRIVATE -fsanitize=fuzzer,address,undefined)
      # Inputs that once failed (tests/fuzz/regressions/<harness>/) are replayed by ctest in build/fuzz.
      if(IS_DIRECTORY "${CMAKE_SOURCE_DIR}/tests/fuzz/regressions/${n}")
        add_test(NAME fuzz_regressions_${n} COMMAND ${n} -runs=0 "${CMAKE_SOURCE_DIR}/tests/fuzz/regressions/${n}")
      endif()
    endforeach()
  endif()
endif()
