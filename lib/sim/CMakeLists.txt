# Simulated worlds, motions and sensors, written in every data set layout (docs/simulation.md).
inspectmap_module(sim
  SOURCES texture.cc mesh.cc world.cc render.cc motion.cc simulator.cc
  PUBLIC_DEPS inspectmap::io
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc yaml-cpp)
# Parallel rendering (rows); output is identical for any thread count.
if(TARGET TBB::tbb)
  target_link_libraries(inspectmap_sim PRIVATE TBB::tbb)
  target_compile_definitions(inspectmap_sim PRIVATE INSPECTMAP_SIM_TBB)
endif()
