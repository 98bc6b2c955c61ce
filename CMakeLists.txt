cmake_minimum_required(VERSION 3.25)
project(inspectmap VERSION 0.1.0 LANGUAGES CXX)

# C++20 everywhere, no compiler extensions.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(INSPECTMAP_BUILD_TESTS "Build the unit tests" ON)
option(INSPECTMAP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# Sanitizers for the whole tree, e.g. -DINSPECTMAP_SANITIZE=address,undefined
# (scripts/sanitize.sh builds build-asan with it and runs the test suite).
set(INSPECTMAP_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list (empty: none)")
# libFuzzer builds (clang only; scripts/fuzz.sh): every library instrumented for
# coverage, ASan and UBSan; the fuzz targets of test/fuzz linked with libFuzzer.
option(INSPECTMAP_FUZZ "Build the libFuzzer targets of test/fuzz (clang)" OFF)
if(INSPECTMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "INSPECTMAP_FUZZ needs clang (CXX=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  if(NOT INSPECTMAP_SANITIZE)
    set(INSPECTMAP_SANITIZE address,undefined)
  endif()
endif()
# Test time limits are multiplied by this (sanitizer builds run 3-10x slower).
if(INSPECTMAP_SANITIZE)
  set(_timeout_scale 8)
else()
  set(_timeout_scale 1)
endif()
set(INSPECTMAP_TEST_TIMEOUT_SCALE ${_timeout_scale} CACHE STRING "Factor on every test's TIMEOUT")
if(INSPECTMAP_SANITIZE)
  add_compile_options(-fsanitize=${INSPECTMAP_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${INSPECTMAP_SANITIZE})
endif()

# ccache when present (the setup script installs it).
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(InspectmapDependencies)
include(InspectmapHelpers)

# Where the shared real-data slices live (tests skip cleanly when absent).
# Default: $INSPECTMAP_SHARED_DATA at configure time, else ../shared/data.
if(DEFINED ENV{INSPECTMAP_SHARED_DATA})
  set(_shared_default "$ENV{INSPECTMAP_SHARED_DATA}")
else()
  set(_shared_default "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data")
endif()
set(INSPECTMAP_SHARED_DATA "${_shared_default}" CACHE PATH
    "Folder holding the shared real data slices (../shared/data)")

if(INSPECTMAP_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(lib)
add_subdirectory(tools)
if(INSPECTMAP_BUILD_TESTS)
  add_subdirectory(test)
endif()
