inspectmap_test(util time SOURCES time_test.cc DEPS inspectmap::util)
inspectmap_test(util text_file SOURCES text_file_test.cc DEPS inspectmap::util)
inspectmap_test(util options SOURCES options_test.cc DEPS inspectmap::util)
inspectmap_test(util atomic_file SOURCES atomic_file_test.cc DEPS inspectmap::util)
