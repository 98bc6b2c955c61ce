# EuRoC-like MAV flight in the vicon_room: stereo 752x480 radtan at 20 Hz (EuRoC cam0
# intrinsics), IMU 200 Hz with ADIS16448 noise, ground truth 200 Hz.
world: worlds/vicon_room.yaml
format: euroc
seed: 1
trajectory:
  profile: mav
  speed_m_s: 1.0
  loops: 2
  waypoints: [-2, -2, 1.2, 45,   0, -2.5, 1.5, 60,   2, -1.5, 1.8, 120,   2.2, 1, 1.5, 180,
              0.5, 2.2, 1.2, 240,  -2, 1.5, 1.6, 300,  -2.5, -0.5, 2.0, 360,  -2, -2, 1.2, 405]
camera:
  model: radtan
  width: 752
  height: 480
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  rate_hz: 20
  stereo: true
  baseline_m: 0.11
