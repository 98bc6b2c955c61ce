# Data set options for EuRoC MAV sequences (inspectmap <cmd> --config FILE).
dataset:
  type: euroc
  # The shared V1_01 slice has no ground-truth csv; point at the full-sequence file:
  # ground_truth: ../shared/data/euroc/groundtruth/V1_01_easy.txt
