inspectmap_module(bag
  SOURCES bag_reader.cc ros1_bag.cc ros2_sqlite_bag.cc mcap_bag.cc ros_messages.cc
          bag_trajectory.cc bag_import.cc
  PUBLIC_DEPS inspectmap::io inspectmap::sensors
  PRIVATE_DEPS ${ROSBAG_STORAGE_LIBRARY} ${ROSLZ4_LIBRARY} BZip2::BZip2
               ${ROSCPP_SERIALIZATION_LIBRARY} ${ROSTIME_LIBRARY}
               ${CPP_COMMON_LIBRARY} ${CONSOLE_BRIDGE_LIBRARY} SQLite::SQLite3
               ${ZSTD_LIBRARY} ${LZ4_LIBRARY} yaml-cpp nlohmann_json::nlohmann_json
               opencv_core opencv_imgproc opencv_imgcodecs TBB::tbb)
target_include_directories(inspectmap_bag SYSTEM PRIVATE ${ROSBAG_INCLUDE_DIRS})
# The ROS 1 message headers need C++17 (std::allocator<void>::rebind): one file.
target_sources(inspectmap_bag PRIVATE ros1_messages.cc)
set_source_files_properties(ros1_messages.cc PROPERTIES COMPILE_OPTIONS "-std=gnu++17")
