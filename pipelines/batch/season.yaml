# Every system on the sequences it applies to, real and simulated, 3 repeats
# (docs/batch.md "Measured"): the real TUM fr1/xyz and fr1/desk slices (RGB-D) and the
# real EuRoC V1_01 slice (stereo, VIO), and simulated runs: the V1_01 motion replayed in
# the vicon room (20 s: stereo, mono, VIO), the TUM Pioneer 360 drive replayed by a ground
# robot in the hall (30 s, RGB-D + stereo: RGB-D, stereo and the visual-wheel systems),
# and the whole simulated corridor (212 s: RGB-D, wheel-RGB-D, beside ORB-SLAM3's RGB-D). ORB-SLAM3's outputs are ingested where they exist.
#
#   INSPECTMAP_SHARED_DATA=../shared/data inspectmap batch pipelines/batch/season.yaml \
#       --out runs/season --cores 2
name: season
repeats: 3
datasets:
  - name: tum_fr1_xyz_first37_rgbd
    path: ${INSPECTMAP_SHARED_DATA}/tum/rgbd_dataset_freiburg1_xyz
    reference: groundtruth.txt
  - name: tum_fr1_desk
    path: ${INSPECTMAP_SHARED_DATA}/tum/rgbd_dataset_freiburg1_desk
    reference: groundtruth.txt
  - name: euroc_v101_first95
    path: ${INSPECTMAP_SHARED_DATA}/euroc/V1_01_easy_first95
    reference: ${INSPECTMAP_SHARED_DATA}/euroc/groundtruth/V1_01_easy.txt
  - name: sim_v101_replay_20s
    simulate: ../../configs/sim/euroc/V1_01_easy.yaml
    duration_s: 20
    set: ["trajectory.replay_file=${INSPECTMAP_SHARED_DATA}/euroc/groundtruth/V1_01_easy.txt", camera.stereo=true]
    reference: mav0/state_groundtruth_estimate0/data.csv
  - name: sim_hall_pioneer_360_30s
    simulate: ../../configs/sim/hall_pioneer_360.yaml
    duration_s: 30
    set: ["trajectory.replay_file=${INSPECTMAP_SHARED_DATA}/tum/groundtruth/rgbd_dataset_freiburg2_pioneer_360.txt",
          camera.stereo=true]
    reference: mav0/state_groundtruth_estimate0/data.csv
  - name: sim_corridor_robot_rgbd        # ORB-SLAM3's RGB-D output on it is in the baselines
    simulate: ../../configs/sim/corridor_robot.yaml
    reference: mav0/state_groundtruth_estimate0/data.csv
systems:
  - name: rgbd
    pipeline: track_eval.yaml
    set: [system=rgbd]
    datasets: [tum_fr1_xyz_first37_rgbd, tum_fr1_desk, sim_hall_pioneer_360_30s, sim_corridor_robot_rgbd]
  - name: stereo
    pipeline: track_eval.yaml
    set: [system=stereo, "track_config=${source_dir}/configs/slam/euroc_stereo.yaml"]
    datasets: [euroc_v101_first95, sim_v101_replay_20s, sim_hall_pioneer_360_30s]
  - name: mono
    pipeline: track_eval.yaml
    set: [system=mono, "track_config=${source_dir}/configs/slam/euroc_mono.yaml", align=sim3]
    align: sim3
    datasets: [sim_v101_replay_20s]
  - name: vio
    pipeline: track_eval.yaml
    set: [system=vio, "track_config=${source_dir}/configs/vio/euroc.yaml"]
    datasets: [euroc_v101_first95, sim_v101_replay_20s]
  - name: wheel-rgbd
    pipeline: track_eval.yaml
    set: [system=wheel-rgbd]
    datasets: [sim_hall_pioneer_360_30s, sim_corridor_robot_rgbd]
  - name: wheel-stereo
    pipeline: track_eval.yaml
    set: [system=wheel-stereo]
    datasets: [sim_hall_pioneer_360_30s]
  - name: wheel-mono
    pipeline: track_eval.yaml
    set: [system=wheel-mono]
    datasets: [sim_hall_pioneer_360_30s]
baselines:
  - name: orbslam3
    pattern: ${INSPECTMAP_SHARED_DATA}/baselines/orbslam3/{seq}/CameraTrajectory.txt
compare: {metric: ate_rmse, align: se3}
resources: {threads: 1, mem_mb: 3000, runtime_min: 30}
