# tests of lib/sim; the shipped worlds are read from the source tree's configs/sim.
foreach(name world consistency output mesh render)
  inspectmap_test(sim ${name} SOURCES ${name}_test.cc sim_test_util.cc DEPS inspectmap::sim TBB::tbb opencv_core opencv_imgcodecs)
  target_compile_definitions(test_sim_${name} PRIVATE
      INSPECTMAP_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
endforeach()
inspectmap_benchmark(sim render SOURCES render_benchmark.cc DEPS inspectmap::sim TBB::tbb opencv_core opencv_imgcodecs)
if(TARGET bench_sim_render)
  target_compile_definitions(bench_sim_render PRIVATE
      INSPECTMAP_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
endif()
# Tracker realism against the real EuRoC / TUM slices (FAST, LSD, KLT of lib/features).
inspectmap_test(sim realism SOURCES realism_test.cc sim_test_util.cc
                DEPS inspectmap::sim inspectmap::features TBB::tbb opencv_core
                     opencv_features2d opencv_imgproc opencv_imgcodecs)
target_compile_definitions(test_sim_realism PRIVATE
    INSPECTMAP_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
# Bad mesh, scenario and world files, one named test per case.
inspectmap_test(sim mesh_bad_input SOURCES mesh_bad_input_test.cc DEPS inspectmap::sim)
# Bad scenarios: missing or short replay files, NaN/Inf numbers (from the shipped configs).
inspectmap_test(sim scenario_bad_input SOURCES scenario_bad_input_test.cc DEPS inspectmap::sim)
target_compile_definitions(test_sim_scenario_bad_input PRIVATE
    INSPECTMAP_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
