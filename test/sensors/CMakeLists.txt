# tests of lib/sensors
inspectmap_test(sensors camera SOURCES camera_test.cc DEPS inspectmap::sensors)
inspectmap_test(sensors calibration SOURCES calibration_test.cc DEPS inspectmap::sensors)
target_compile_definitions(test_sensors_calibration PRIVATE
    INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
inspectmap_test(sensors rectification SOURCES rectification_test.cc DEPS inspectmap::sensors)
inspectmap_test(sensors sensor_yaml_bad_input SOURCES sensor_yaml_bad_input_test.cc DEPS inspectmap::sensors)
