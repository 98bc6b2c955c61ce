# A EuRoC MAV sequence (or a simulated run in its layout), stereo: track cam0 + cam1,
# export the map (PLY, PCD, COLMAP, OctoMap), evaluate against the ground truth (SE(3):
# stereo has metric scale), report.
#
#   inspectmap run pipelines/euroc_stereo.yaml --dataset MH_01_easy --out runs/mh01
#   inspectmap run pipelines/euroc_stereo.yaml --dataset SIM --set ground_truth=SIM/mav0/state_groundtruth_estimate0/data.csv
name: euroc_stereo
variables:
  ground_truth: "${dataset}/mav0/state_groundtruth_estimate0/data.csv"
  slam_config: "${source_dir}/configs/slam/euroc_stereo.yaml"
stages:
  - name: track
    command: track
    args:
      dataset: "${dataset}"
      config: "${slam_config}"
    inputs: ["${dataset}", "${slam_config}"]
  - name: export
    command: export
    args:
      run: "${stage:track}"
      to: [ply, pcd, colmap, octomap]
      set:
        - up_axis=z          # EuRoC's body frame (IMU) has z up at the start
  - name: eval
    command: eval
    args:
      ref: "${ground_truth}"
      est: "${stage:track}/trajectory.txt"
      align: se3
      interpolate: true
    inputs: ["${ground_truth}"]
  - name: report
    command: report
    args:
      run: "${run}"
    inputs: ["stage:track", "stage:export", "stage:eval"]
