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
