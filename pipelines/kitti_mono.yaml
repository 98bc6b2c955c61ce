# A KITTI odometry sequence, monocular: track image_0, export the map (PLY, COLMAP),
# evaluate against the sequence's poses after a Sim(3) alignment (monocular scale is
# arbitrary; the recovered scale and the KITTI drift are in the report), report.
#
#   inspectmap run pipelines/kitti_mono.yaml --dataset ../shared/data/kitti/07_first160 \
#       --set poses=../shared/data/kitti/07_first160/poses_07_first160_from_egusa.txt --out runs/kitti07
name: kitti_mono
variables:
  poses: "${dataset}/poses.txt"   # KITTI poses of the sequence (3x4 row-major per frame)
  slam_config: "${source_dir}/configs/slam/kitti_mono.yaml"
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
      to: [ply, colmap]
      set:
        - up_axis=-y         # KITTI maps start at the first camera, whose y points down
  - name: eval
    command: eval
    args:
      ref: "${poses}"
      ref-kitti-times: "${dataset}/times.txt"
      est: "${stage:track}/trajectory.txt"
      align: sim3
    inputs: ["${poses}"]
  - name: report
    command: report
    args:
      run: "${run}"
    inputs: ["stage:track", "stage:export", "stage:eval"]
