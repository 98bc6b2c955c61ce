# Memory of long runs (issue 22, docs/reliability.md): the 212 s corridor inspection
# (configs/sim/corridor_robot.yaml: 50 m down, turn, 50 m back; 15 Hz, 3180 frames) with
# a stereo camera, depth, IMU and wheels, tracked by every system, then loop closure and
# global BA over the RGB-D run. The runner records each stage's peak resident memory in
# RUN/manifest.json (stages[].peak_rss_mb); scripts/memory_bench.sh runs this and
# writes reports/memory/results.md.
#
#   inspectmap run pipelines/memory.yaml --out runs/memory
name: memory
variables:
  duration: 212              # simulated seconds (the whole scenario: 3180 frames at 15 Hz)
  scenario: "${source_dir}/configs/sim/corridor_robot.yaml"
stages:
  - name: simulate
    command: simulate
    args:
      scenario: "${scenario}"
      duration: "${duration}"
      set: ["camera.stereo=true"]
    inputs: ["${scenario}", "${source_dir}/configs/sim/worlds"]
  - name: rgbd
    command: track
    args: {dataset: "${stage:simulate}", system: rgbd, quiet: true}
  - name: stereo
    command: track
    args: {dataset: "${stage:simulate}", system: stereo, quiet: true}
  - name: mono
    command: track
    args: {dataset: "${stage:simulate}", system: mono, quiet: true}
  - name: vio
    command: track
    args: {dataset: "${stage:simulate}", system: vio, quiet: true}
  - name: wheel
    command: track
    args: {dataset: "${stage:simulate}", system: wheel-rgbd, quiet: true}
  - name: refine
    command: refine
    args: {run: "${stage:rgbd}"}
  - name: export
    command: export
    args:
      run: "${stage:wheel}"
      to: [ply, octomap, grid]
      set: [up_axis=z]
