# The sliding-window VIO on EuRoC MAV (cam0 + imu0; real or simulated in EuRoC's layout):
#   inspectmap track --dataset MH_01_easy --config configs/vio/euroc.yaml --out runs/mh01
# Noise densities come from imu0/sensor.yaml; the values below are the defaults
# (VioOptions, lib/estimator/vio_options.h), chosen on the suite in docs/vio.md.
track:
  system: vio
vio:
  window_size: 10
  keyframe_parallax_px: 10
  imu_noise_scale: 2
  imu_walk_scale: 2
  pixel_sigma_px: 1.5
  solver_iterations: 8
  frontend:
    tracking: semi_direct   # or klt (docs/vio.md, "Semi-direct front end")
    tracker:
      max_tracks: 150
