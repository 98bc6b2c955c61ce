# tests of lib/optim (jacobian_check.h: numeric Jacobians through the manifolds)
foreach(name imu_residual wheel_residual rgbd_residual relative_pose_residual stereo_residual
             inverse_depth_residual marginalization line_residual diagonal_prior split_pose_residual)
  inspectmap_test(optim ${name} SOURCES ${name}_test.cc DEPS inspectmap::optim)
endforeach()
inspectmap_benchmark(optim residual SOURCES residual_benchmark.cc
                     DEPS inspectmap::optim inspectmap_test_support)
