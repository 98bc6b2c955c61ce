inspectmap_test(map map SOURCES map_test.cc DEPS inspectmap::map)
