# inspectmap_module(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Defines the library target inspectmap_<NAME> (alias inspectmap::<NAME>) for lib/<NAME>.
function(inspectmap_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  # Layering: a module may only link modules added before it (lib/CMakeLists.txt
  # lists them in layer order), so a wrong-way dependency fails at configure time.
  foreach(dep IN LISTS ARG_PUBLIC_DEPS ARG_PRIVATE_DEPS)
    if(dep MATCHES "^inspectmap::" AND NOT TARGET ${dep})
      message(FATAL_ERROR "module ${name} links ${dep}, which is not below it in the layer "
                          "order of lib/CMakeLists.txt (docs/architecture.md)")
    endif()
  endforeach()
  add_library(inspectmap_${name} ${ARG_SOURCES})
  add_library(inspectmap::${name} ALIAS inspectmap_${name})
  target_include_directories(inspectmap_${name} PUBLIC
      "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib>")
  target_link_libraries(inspectmap_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(inspectmap_${name} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# inspectmap_test(MODULE NAME SOURCES ... [DEPS ...])
# A GoogleTest program registered with ctest as <MODULE>/<NAME>.
function(inspectmap_test module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target test_${module}_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main
                        inspectmap_test_support)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  add_test(NAME ${module}/${name} COMMAND ${target})
  set_tests_properties(${module}/${name} PROPERTIES
      ENVIRONMENT "INSPECTMAP_SHARED_DATA=${INSPECTMAP_SHARED_DATA}")
  inspectmap_test_timeout(${module}/${name} 300)
endfunction()

# inspectmap_test_timeout(TEST SECONDS): the test's time limit, times
# INSPECTMAP_TEST_TIMEOUT_SCALE (sanitizer builds).
function(inspectmap_test_timeout test seconds)
  math(EXPR limit "${seconds} * ${INSPECTMAP_TEST_TIMEOUT_SCALE}")
  set_tests_properties(${test} PROPERTIES TIMEOUT ${limit})
endfunction()

# inspectmap_benchmark(MODULE NAME SOURCES ... [DEPS ...])
# A Google Benchmark program bench_<MODULE>_<NAME>. Not part of the default ctest
# run; scripts/bench.sh runs every benchmark and writes reports/benchmarks/.
function(inspectmap_benchmark module name)
  if(NOT INSPECTMAP_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target bench_${module}_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} benchmark::benchmark benchmark::benchmark_main)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  set_property(GLOBAL APPEND PROPERTY INSPECTMAP_BENCHMARKS ${target})
endfunction()
