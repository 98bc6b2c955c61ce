# tests of lib/place: the vocabulary tree, its file and the keyframe database.
inspectmap_test(place vocabulary SOURCES vocabulary_test.cc
                DEPS inspectmap::place inspectmap::features inspectmap::io inspectmap_test_support opencv_core)
inspectmap_test(place vocabulary_bad_input SOURCES vocabulary_bad_input_test.cc DEPS inspectmap::place)
