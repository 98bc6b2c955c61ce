# Loop closure and global BA of a finished run (issue 18, docs/loop.md): the 212 s
# simulated corridor (configs/sim/corridor_robot.yaml: down a 60 m corridor and back to
# the start) tracked by the RGB-D system with its online loop closure off, refined
# offline (`inspectmap refine`: bag-of-words loops, pose graph, global BA), both
# trajectories evaluated against the simulator's exact ground truth, the refined map
# exported, one report.
#
#   inspectmap run pipelines/loop_closure.yaml --out runs/loop      # ~12 min of rendering
#   inspectmap run pipelines/loop_closure.yaml --out runs/loop --set online_loops=true
#   inspectmap run pipelines/loop_closure.yaml --out runs/short --set duration=8 --set align=posyaw
#
# Measured (docs/loop.md): ATE 0.205 m (odometry) -> 0.029 m (refined), se3 alignment.
name: loop_closure
variables:
  duration: 212              # the whole run: the loop closes at its end
  seed: 1
  scenario: "${source_dir}/configs/sim/corridor_robot.yaml"
  online_loops: false        # the tracker's own (spatial) loop closure
  align: se3                 # posyaw for a short, straight --set duration (se3 needs a non-collinear route)
stages:
  - name: simulate
    command: simulate
    args:
      scenario: "${scenario}"
      duration: "${duration}"
      seed: "${seed}"
    inputs: ["${scenario}", "${source_dir}/configs/sim/worlds"]
  - name: track
    command: track
    args:
      dataset: "${stage:simulate}"
      system: rgbd
      set: ["loop.enabled=${online_loops}"]
  - name: refine
    command: refine
    args:
      run: "${stage:track}"
      ground-truth: "${stage:simulate}/mav0/state_groundtruth_estimate0/data.csv"
  - name: eval_odometry
    command: eval
    args:
      ref: "${stage:simulate}/mav0/state_groundtruth_estimate0/data.csv"
      est: "${stage:track}/trajectory.txt"
      align: "${align}"
  - name: eval
    command: eval
    args:
      ref: "${stage:simulate}/mav0/state_groundtruth_estimate0/data.csv"
      est: "${stage:refine}/trajectory.txt"
      align: "${align}"
  - name: export
    command: export
    args:
      run: "${stage:refine}"
      to: [ply, colmap]
  - name: report
    command: report
    args:
      run: "${run}"
    inputs: ["stage:track", "stage:refine", "stage:eval_odometry", "stage:eval", "stage:export"]
