# tests of lib/inertial (simulation.h: analytic motions shared with test/optim)
foreach(name imu_preintegration wheel_preintegration static_init imu_euroc)
  inspectmap_test(inertial ${name} SOURCES ${name}_test.cc DEPS inspectmap::inertial)
endforeach()
inspectmap_benchmark(inertial preintegration SOURCES preintegration_benchmark.cc
                     DEPS inspectmap::inertial inspectmap_test_support)
