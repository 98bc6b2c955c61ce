# Ceres residuals (IMU, wheel, planar prior, RGB-D, stereo, relative pose, inverse-depth
# reprojection, diagonal Gaussian priors), the marginalisation prior of the sliding window, and the SE3
# pose manifold.
# Ceres is public: the residuals derive from ceres::SizedCostFunction.
inspectmap_module(optim
  SOURCES pose_manifold.cc imu_residual.cc wheel_residual.cc rgbd_residual.cc
          relative_pose_residual.cc stereo_residual.cc inverse_depth_residual.cc marginalization.cc
          line_residual.cc diagonal_prior.cc
  PUBLIC_DEPS inspectmap::inertial Ceres::ceres)
