# Localisation in a saved map (issue 19, docs/localise.md): the office desk mapped by one
# simulated hand-held RGB-D run, then a later visit (configs/sim/office_desk_revisit.yaml:
# another path, darker images with a stronger exposure swing, two objects moved on the
# desk) localised in that map with the map fixed. Both runs' ground truths are in the
# simulator's world frame, so the localised trajectory is evaluated with the ONE
# alignment found for the mapping run (eval --alignment-from), not fitted to itself.
# The map's grid is exported with both routes drawn on it (red: mapping run, blue: the
# localised run).
#
#   inspectmap run pipelines/relocalise.yaml --out runs/relocalise
#   inspectmap run pipelines/relocalise.yaml --out runs/reloc_short --set duration=6
name: relocalise
variables:
  duration: 0                # seconds of each run (0: the whole path)
  map_scenario: "${source_dir}/configs/sim/office_desk_handheld.yaml"
  revisit_scenario: "${source_dir}/configs/sim/office_desk_revisit.yaml"
  system: rgbd               # the revisit's odometry (none: map tracking alone)
stages:
  - name: simulate_map
    command: simulate
    args:
      scenario: "${map_scenario}"
      duration: "${duration}"
    inputs: ["${map_scenario}", "${source_dir}/configs/sim/worlds"]
  - name: simulate_revisit
    command: simulate
    args:
      scenario: "${revisit_scenario}"
      duration: "${duration}"
    inputs: ["${revisit_scenario}", "${source_dir}/configs/sim/worlds"]
  - name: track_map
    command: track
    args:
      dataset: "${stage:simulate_map}"
      system: rgbd
  - name: eval_map
    command: eval
    args:
      ref: "${stage:simulate_map}/groundtruth.txt"
      est: "${stage:track_map}/trajectory.txt"
      align: se3
  - name: localise
    command: localise
    args:
      map: "${stage:track_map}"
      dataset: "${stage:simulate_revisit}"
      system: "${system}"
  - name: eval
    command: eval
    args:
      ref: "${stage:simulate_revisit}/groundtruth.txt"
      est: "${stage:localise}/trajectory.txt"
      alignment-from: "${stage:eval_map}/metrics.json"
  - name: export
    command: export
    args:
      run: "${stage:track_map}"
      to: [grid, ply]
      route: ["${stage:localise}/trajectory.txt"]
  - name: report
    command: report
    args:
      run: "${run}"
    inputs: ["stage:track_map", "stage:eval_map", "stage:localise", "stage:eval", "stage:export"]
