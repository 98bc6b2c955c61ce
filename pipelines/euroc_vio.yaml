# A EuRoC MAV sequence (or a simulated run in its layout), visual-inertial: the sliding-
# window VIO on cam0 + imu0 (world = gravity-aligned IMU frame), then
# export the map (PLY, PCD, COLMAP), evaluate against the ground truth (SE(3): the VIO
# has metric scale; posyaw is the 4-DoF alternative), report.
#
#   inspectmap run pipelines/euroc_vio.yaml --dataset MH_01_easy --out runs/mh01
#   inspectmap run pipelines/euroc_vio.yaml --dataset SIM --set ground_truth=SIM/mav0/state_groundtruth_estimate0/data.csv
#   inspectmap run pipelines/euroc_vio.yaml --dataset MH_01_easy --set vio_config=configs/vio/euroc_stereo.yaml   # stereo + IMU
name: euroc_vio
variables:
  ground_truth: "${dataset}/mav0/state_groundtruth_estimate0/data.csv"
  vio_config: "${source_dir}/configs/vio/euroc.yaml"
stages:
  - name: track
    command: track
    args:
      dataset: "${dataset}"
      config: "${vio_config}"
    inputs: ["${dataset}", "${vio_config}"]
  - name: export
    command: export
    args:
      run: "${stage:track}"
      to: [ply, pcd, colmap]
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
