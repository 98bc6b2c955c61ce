# TUM fr1/desk-like hand-held RGB-D sweep over the office desk: 640x480 pinhole with
# fr1's focal lengths (no distortion, so NOT the fr1 preset: read it with
# --calibration DIR/calibration.yaml), colour 30 Hz, Kinect-like depth, 0.2-0.5 m/s.
world: worlds/office_desk.yaml
format: tum
seed: 1
trajectory:
  profile: handheld
  speed_m_s: 0.35
  wobble_deg: 10
  wobble_dt_s: 0.3
  waypoints: [-0.9, -0.6, 1.4, 60,   -0.3, -0.7, 1.5, 85,   0.4, -0.6, 1.45, 110,
              0.9, -0.2, 1.4, 140,   0.6, 0.0, 1.5, 120,   -0.2, -0.4, 1.55, 90,  -0.8, -0.5, 1.4, 70]
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [517.3, 516.5, 318.6, 255.3]
  rate_hz: 30
  stereo: false
  mount_xyz: [0, 0, 0]
  mount_pitch_deg: 35            # looking down onto the desk
depth:
  enabled: true
  max_depth_m: 6
imu:
  enabled: false
