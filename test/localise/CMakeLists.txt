# tests of lib/localise: simulated revisits of the office desk localised in its map, a run
# of another place, unreadable frames, another camera, `inspectmap localise` end to end.
inspectmap_test(localise localise SOURCES localise_test.cc
                DEPS inspectmap::localise inspectmap::slam inspectmap::eval inspectmap::sim inspectmap::export
                     inspectmap_test_support)
target_compile_definitions(test_localise_localise PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>"
                           INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_localise_localise PRIVATE ${PROJECT_SOURCE_DIR}/test/tools)
add_dependencies(test_localise_localise inspectmap)
