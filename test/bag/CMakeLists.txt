# Bag readers, message decoders, trajectories from bags. The ROS 1 test bags are
# written with the real rosbag API (ros1_test_writer.cc, C++17 for the ROS headers).
inspectmap_test(bag bag SOURCES bag_test.cc import_test.cc ros1_test_writer.cc ros2_test_writer.cc
                DEPS inspectmap::bag inspectmap::io SQLite::SQLite3 yaml-cpp opencv_imgcodecs opencv_core ${ROSBAG_STORAGE_LIBRARY}
                     ${ROSCPP_SERIALIZATION_LIBRARY} ${ROSTIME_LIBRARY} ${CPP_COMMON_LIBRARY}
                     ${CONSOLE_BRIDGE_LIBRARY})
target_include_directories(test_bag_bag SYSTEM PRIVATE ${ROSBAG_INCLUDE_DIRS})
set_source_files_properties(ros1_test_writer.cc PROPERTIES COMPILE_OPTIONS "-std=gnu++17")
inspectmap_benchmark(bag import SOURCES import_benchmark.cc ros1_test_writer.cc
                     DEPS inspectmap::bag inspectmap_test_support yaml-cpp opencv_imgcodecs opencv_core
                          ${ROSBAG_STORAGE_LIBRARY} ${ROSCPP_SERIALIZATION_LIBRARY} ${ROSTIME_LIBRARY}
                          ${CPP_COMMON_LIBRARY} ${CONSOLE_BRIDGE_LIBRARY})
if(TARGET bench_bag_import)
  target_include_directories(bench_bag_import SYSTEM PRIVATE ${ROSBAG_INCLUDE_DIRS})
endif()
