# Tests mirror lib/: test/<module>/<name>_test.cc is registered as <module>/<name>.
add_library(inspectmap_test_support STATIC support/test_support.cc)
target_include_directories(inspectmap_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(inspectmap_test_support PRIVATE
    INSPECTMAP_SHARED_DATA_DEFAULT="${INSPECTMAP_SHARED_DATA}")
target_link_libraries(inspectmap_test_support PUBLIC inspectmap::util GTest::gtest Eigen3::Eigen)

add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(sensors)
add_subdirectory(io)
add_subdirectory(tools)
add_subdirectory(inertial)
add_subdirectory(optim)
add_subdirectory(eval)
add_subdirectory(sim)
add_subdirectory(features)
