inspectmap_test(io trajectory SOURCES trajectory_test.cc DEPS inspectmap::io)
inspectmap_test(io dataset SOURCES dataset_test.cc DEPS inspectmap::io opencv_imgcodecs)
inspectmap_test(io reader_bad_input SOURCES reader_bad_input_test.cc DEPS inspectmap::io opencv_imgcodecs)
