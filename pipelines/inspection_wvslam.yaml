# The default pipeline for inspection runs (the inspection-run layout: cam0 + depth0 +
# wheel0, docs/formats.md): the visual-wheel system (seed 3, W-VSLAM; docs/wvslam.md)
# tracks the run with wheel preintegration factors, online wheel calibration, loop
# closure and the final global MAP over all keyframes (all inside `track`, issue 17;
# issue 18 makes loop closure and global BA a stage of their own), then the map is
# exported (point cloud, OctoMap, 2-D occupancy grid of the route), the trajectory
# evaluated against the run's ground truth, and one HTML page reports it all.
#
#   inspectmap run pipelines/inspection_wvslam.yaml --dataset RUN --out runs/inspection
#   inspectmap run pipelines/inspection_wvslam.yaml --dataset RUN --out OUT --set system=wheel-mono
#
# A simulated run to try it on:
#   inspectmap simulate --scenario configs/sim/corridor_robot.yaml --out sim_corridor
name: inspection_wvslam
variables:
  system: wheel-rgbd         # wheel-rgbd, wheel-stereo or wheel-mono (the seed's set-up)
  ground_truth: "${dataset}/mav0/state_groundtruth_estimate0/data.csv"
  align: se3                 # posyaw for a run that only drives straight
  # Height band of the occupancy grid in the track's world frame (the first body frame,
  # z up; the simulated robot's body is 0.3 m above the floor).
  grid_z_min: -0.2
  grid_z_max: 0.6
stages:
  - name: track
    command: track
    args:
      dataset: "${dataset}"
      system: "${system}"
    inputs: ["${dataset}"]
  - name: export
    command: export
    args:
      run: "${stage:track}"
      to: [ply, octomap, grid]
      set:
        - up_axis=z
        - "grid.z_min_m=${grid_z_min}"
        - "grid.z_max_m=${grid_z_max}"
  - name: eval
    command: eval
    args:
      ref: "${ground_truth}"
      est: "${stage:track}/trajectory.txt"
      align: "${align}"
    inputs: ["${ground_truth}"]
  - name: report
    command: report
    args:
      run: "${run}"
    inputs: ["stage:track", "stage:export", "stage:eval"]
