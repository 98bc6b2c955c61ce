# The built-in demo (`scripts/setup.sh demo`, README "Quick start"): a ground robot
# inspects the 60 m corridor world with an RGB-D camera (configs/sim/corridor_robot.yaml:
# it stands for 2 s, then drives straight at 0.5 m/s), is tracked, its map exported in
# every format, its trajectory evaluated against the simulator's exact ground truth,
# and one HTML page reports it all. No data needed.
#
#   inspectmap run pipelines/demo.yaml --out runs/demo          # then open runs/demo/report/index.html
#   inspectmap run pipelines/demo.yaml --set duration=20        # a longer drive: re-runs everything
#   inspectmap run pipelines/demo.yaml --set grid_z_max=0.4     # re-runs export and report only
#
# Rendering costs ~0.2-0.3 s per 640x480 frame (15 Hz) on this 2-core machine, so the
# duration bounds the demo's time (docs/pipelines.md has the measurements).
name: demo
variables:
  duration: 10               # simulated seconds: 2 s standing, then 4 m along the corridor
  seed: 1                    # noise realisation of the simulation
  scenario: "${source_dir}/configs/sim/corridor_robot.yaml"
  # Height band of the occupancy grid in the track's world frame: the first body frame
  # (z up, body 0.3 m above the floor), so the floor is at z = -0.3 m.
  grid_z_min: -0.2
  grid_z_max: 0.6
  # Geo anchor of the map origin for GeoJSON/KML: latitude, longitude [deg], ellipsoidal
  # height [m], heading [deg] (an example: Zurich main station, map +y due north).
  geo_anchor: "[47.378177, 8.540192, 408, 0]"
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
  - name: export
    command: export
    args:
      run: "${stage:track}"
      to: [ply, pcd, colmap, octomap, grid, geojson, kml]
      set:
        - up_axis=z
        - "grid.z_min_m=${grid_z_min}"
        - "grid.z_max_m=${grid_z_max}"
        - "geo.anchor=${geo_anchor}"
  - name: eval
    command: eval
    args:
      ref: "${stage:simulate}/mav0/state_groundtruth_estimate0/data.csv"
      est: "${stage:track}/trajectory.txt"
      align: posyaw          # a straight drive leaves roll/pitch about it unobservable for se3
  - name: report
    command: report
    args:
      run: "${run}"
    inputs: ["stage:track", "stage:export", "stage:eval"]
