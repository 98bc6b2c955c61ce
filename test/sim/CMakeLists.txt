# tests of lib/sim; the shipped worlds are read from the source tree's configs/sim.
foreach(name world consistency output)
  inspectmap_test(sim ${name} SOURCES ${name}_test.cc sim_test_util.cc DEPS inspectmap::sim TBB::tbb opencv_core)
  target_compile_definitions(test_sim_${name} PRIVATE
      INSPECTMAP_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
endforeach()
inspectmap_benchmark(sim render SOURCES render_benchmark.cc DEPS inspectmap::sim TBB::tbb opencv_core)
if(TARGET bench_sim_render)
  target_compile_definitions(bench_sim_render PRIVATE
      INSPECTMAP_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
endif()
