# EuRoC MH-like flight through the 20 x 20 x 10 m machine_hall at up to ~2 m/s.
world: worlds/machine_hall.yaml
format: euroc
seed: 1
trajectory:
  profile: mav
  speed_m_s: 1.5
  waypoints: [0, -8, 1.5, 90,   3, -3, 3, 80,   2, 2, 5, 150,   -3, 3, 6, 220,
              -4, -2, 4, 300,   0, -4, 2.5, 400,   4, 0, 2, 450,   0, -8, 1.5, 450]
camera:
  model: radtan
  width: 752
  height: 480
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  rate_hz: 20
  stereo: true
