inspectmap_test(io trajectory SOURCES trajectory_test.cc DEPS inspectmap::io)
