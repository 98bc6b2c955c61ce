# Data set options for TUM RGB-D freiburg1 sequences (inspectmap <cmd> --config FILE).
# Every key maps onto DatasetOptions (lib/io/dataset.h); unknown keys are errors.
dataset:
  type: tum                 # euroc | tum | kitti | inspection | auto
  tum_preset: fr1           # camera calibration preset (configs/tum/fr1.yaml)
  rgbd_max_gap_s: 0.02      # largest colour/depth stamp difference [s] (TUM associate.py default)
