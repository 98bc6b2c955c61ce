# The sliding-window VIO with stereo + IMU on EuRoC MAV (cam0 + cam1 + imu0; real or
# simulated in EuRoC's layout): each frame's tracks are matched into cam1, whose
# reprojections observe depth and scale from the first frame (docs/vio.md, "Stereo + IMU").
#   inspectmap track --dataset MH_01_easy --config configs/vio/euroc_stereo.yaml --out runs/mh01_stereo
# The other values are the defaults of configs/vio/euroc.yaml.
track:
  system: vio
vio:
  stereo: true
  stereo_pixel_sigma_px: 2.1   # the right observations (1.5 px x sqrt(2), docs/vio.md)
  stereo_matching:
    window_px: 21
    max_epipolar_px: 1.5
stereo_max_gap_s: 0.003
