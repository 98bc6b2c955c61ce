# tests of lib/loop: refine over synthetic maps with exactly known loops and drift, and
# `inspectmap refine` / `inspectmap vocab` end to end (exit codes, one-line errors).
inspectmap_test(loop refine SOURCES refine_test.cc
                DEPS inspectmap::loop inspectmap::map inspectmap::place inspectmap::sim inspectmap_test_support fmt::fmt
                     nlohmann_json::nlohmann_json)
target_compile_definitions(test_loop_refine PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>"
                           INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_loop_refine PRIVATE ${PROJECT_SOURCE_DIR}/test/tools)
add_dependencies(test_loop_refine inspectmap)
# Scale: global BA of a 1000-keyframe, 100 000-point synthetic map; the whole refine.
inspectmap_benchmark(loop refine SOURCES refine_benchmark.cc DEPS inspectmap::loop inspectmap::map)
if(TARGET bench_loop_refine)
  target_include_directories(bench_loop_refine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
# inspectmap merge: two simulated desk runs merged, another place left out, the CLI.
inspectmap_test(loop merge SOURCES merge_test.cc
                DEPS inspectmap::loop inspectmap::slam inspectmap::sim inspectmap::eval inspectmap_test_support)
target_compile_definitions(test_loop_merge PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>"
                           INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_loop_merge PRIVATE ${PROJECT_SOURCE_DIR}/test/tools)
add_dependencies(test_loop_merge inspectmap)
