# A TUM RGB-D sequence (a folder with rgb.txt, depth.txt, groundtruth.txt): track it,
# export the map (PLY, PCD, COLMAP, OctoMap), evaluate against the sequence's ground
# truth, report.
#
#   inspectmap run pipelines/tum_rgbd.yaml --dataset ../shared/data/tum/rgbd_dataset_freiburg1_xyz \
#       --out runs/fr1_xyz
#   inspectmap run pipelines/tum_rgbd.yaml --dataset DIR --out RUN --set rgbd_config=my_tracker.yaml
#
# The camera comes from the folder name (fr1/fr2/fr3 presets, configs/tum/); the data set
# and tracker settings from `rgbd_config` (`track --config`: configs/slam/tum_fr1.yaml).
name: tum_rgbd
variables:
  rgbd_config: "${source_dir}/configs/slam/tum_fr1.yaml"
  align: se3                 # the camera moves in 6 DoF: SE(3) alignment, no scale
stages:
  - name: track
    command: track
    args:
      dataset: "${dataset}"
      config: "${rgbd_config}"  # its dataset: and rgbd: sections
    inputs: ["${dataset}", "${rgbd_config}"]
  - name: export
    command: export
    args:
      run: "${stage:track}"
      to: [ply, pcd, colmap, octomap]
      set:
        - up_axis=-y         # TUM maps start at the first camera, whose y points down
  - name: eval
    command: eval
    args:
      ref: "${dataset}/groundtruth.txt"
      est: "${stage:track}/trajectory.txt"
      align: "${align}"
    inputs: ["${dataset}/groundtruth.txt"]
  - name: report
    command: report
    args:
      run: "${run}"
    inputs: ["stage:track", "stage:export", "stage:eval"]
