# The sliding-window VIO with the faster semi-direct settings (docs/vio.md, "Semi-direct
# front end"): tracks without a depth aligned on two pyramid levels instead of three, new
# corners only below 70 % of the budget. On the 18 EuRoC replays its front end takes
# 0.47x KLT's time (the default's 0.55x) for a mean ATE of 0.024 / 0.098 m (simulated /
# real IMU) against the default's 0.022 / 0.088 m and KLT's 0.041 / 0.103 m.
#   inspectmap track --dataset MH_01_easy --config configs/vio/euroc_fast.yaml --out runs/mh01
track:
  system: vio
vio:
  frontend:
    tracking: semi_direct
    semi_direct:
      levels_without_depth: 2
      replenish_below: 0.7
