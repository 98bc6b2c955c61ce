inspectmap_test(io trajectory SOURCES trajectory_test.cc DEPS inspectmap::io)
inspectmap_test(io dataset SOURCES dataset_test.cc DEPS inspectmap::io opencv_imgcodecs)
inspectmap_test(io reader_bad_input SOURCES reader_bad_input_test.cc DEPS inspectmap::io opencv_imgcodecs)
# Bad images: zero-byte, truncated JPEG/PGM, 8-bit depth, a size that is not the camera's.
inspectmap_test(io image_bad_input SOURCES image_bad_input_test.cc
                DEPS inspectmap::io inspectmap::slam inspectmap::baselines opencv_imgcodecs opencv_core)
# Bad trajectory files: NaN/Inf, unsorted/duplicate stamps, empty files, bad quaternions.
inspectmap_test(io trajectory_bad_input SOURCES trajectory_bad_input_test.cc DEPS inspectmap::io)
# The fast PNG path against cv::imdecode: every layout and filter type, declined and
# damaged files, real TUM and EuRoC images.
inspectmap_test(io png_decode SOURCES png_decode_test.cc DEPS inspectmap::io opencv_imgcodecs opencv_core z)
inspectmap_benchmark(io png_decode SOURCES png_decode_benchmark.cc DEPS inspectmap::io opencv_imgcodecs opencv_core)
