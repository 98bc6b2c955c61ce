# IMU and wheel-odometry preintegration, static initialisation (docs/inertial.md).
# Ceres stays out of here: the residuals on these measurements live in lib/optim.
inspectmap_module(inertial
  SOURCES imu_preintegration.cc static_init.cc wheel_preintegration.cc
  PUBLIC_DEPS inspectmap::io)
