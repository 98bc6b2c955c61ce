inspectmap_test(eval evaluate SOURCES evaluate_test.cc DEPS inspectmap::eval)
inspectmap_test(eval real_data SOURCES real_data_test.cc DEPS inspectmap::eval)
inspectmap_test(eval report SOURCES report_test.cc DEPS inspectmap::eval nlohmann_json::nlohmann_json)
inspectmap_test(eval compare SOURCES compare_test.cc DEPS inspectmap::eval)
# eval of a 100 000-pose pair with RPE at 10 deltas (docs/evaluation.md has the timing).
inspectmap_benchmark(eval evaluate SOURCES evaluate_benchmark.cc DEPS inspectmap::eval)
