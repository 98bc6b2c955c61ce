inspectmap_test(io trajectory SOURCES trajectory_test.cc DEPS inspectmap::io)
inspectmap_test(io dataset SOURCES dataset_test.cc DEPS inspectmap::io opencv_imgcodecs)
