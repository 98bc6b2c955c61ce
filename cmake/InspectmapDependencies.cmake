# Every dependency comes from a Debian 12 package; nothing is downloaded or vendored.
# Heavy libraries (OpenCV, Ceres, PCL, OctoMap) are linked PRIVATE by the modules that
# use them so their headers stay out of widely included headers.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d
             line_descriptor video rgbd)
# Debian builds OpenCV contrib without the non-free xfeatures2d (SURF); SIFT is in
# features2d since 4.4 and GMS in xfeatures2d is therefore unavailable.
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
# libdeflate (Debian's libdeflate-dev, which libtiff-dev already depends on) inflates
# PNG image data for lib/io/png_decode.cc; it ships no CMake config.
find_path(LIBDEFLATE_INCLUDE_DIR libdeflate.h REQUIRED)
find_library(LIBDEFLATE_LIBRARY deflate REQUIRED)
# Bags: ROS 1 through rosbag_storage and the ROS message headers (Debian's ROS 1
# packages), ROS 2 .db3 through sqlite3, MCAP chunks through zstd / lz4.
find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage REQUIRED)
find_library(ROSLZ4_LIBRARY roslz4 REQUIRED)
find_package(BZip2 REQUIRED)
find_library(ROSCPP_SERIALIZATION_LIBRARY roscpp_serialization REQUIRED)
find_library(ROSTIME_LIBRARY rostime REQUIRED)
find_library(CPP_COMMON_LIBRARY cpp_common REQUIRED)
find_library(CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
find_path(ROS_MESSAGE_HEADERS geometry_msgs/PoseStamped.h REQUIRED)
# rosbag/bag.h includes pluginlib (Debian installs it and its own includes one level
# down, /usr/include/<pkg>/<pkg>/; rosbag_storage.pc names a pluginlib.pc that does
# not exist), so the folders are found here.
set(ROSBAG_INCLUDE_DIRS ${ROS_MESSAGE_HEADERS})
foreach(_h pluginlib/class_loader.hpp class_loader/class_loader.hpp
           ament_index_cpp/get_resource.hpp rcpputils/shared_library.hpp
           rcutils/logging_macros.h)
  string(REGEX REPLACE "/.*" "" _pkg "${_h}")
  find_path(_dir_${_pkg} ${_h} PATH_SUFFIXES ${_pkg} REQUIRED)
  list(APPEND ROSBAG_INCLUDE_DIRS ${_dir_${_pkg}})
endforeach()
find_package(SQLite3 REQUIRED)
find_library(ZSTD_LIBRARY zstd REQUIRED)
find_library(LZ4_LIBRARY lz4 REQUIRED)
find_package(Threads REQUIRED)
find_package(octomap REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib 2.1 REQUIRED)
# Debian's VTK (loaded by PCL) declares VTK::mpi with MPI::MPI_C in its link interface;
# opencv_rgbd links opencv_viz, which depends on VTK targets, so without MPI's C target
# the generate step fails. FindMPI needs the C language for that component.
enable_language(C)
find_package(MPI QUIET COMPONENTS C)
# PCL's config is slow and noisy; only its io/common components are needed.
find_package(PCL 1.13 QUIET REQUIRED COMPONENTS common io)
if(INSPECTMAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(INSPECTMAP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
# COLMAP 3.8 is used through its `colmap` program, located at run time.
find_program(COLMAP_EXECUTABLE colmap)
