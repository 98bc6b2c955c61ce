# A small batch (the test in test/pipeline/batch_test.sh and docs/batch.md): the real TUM
# fr1/xyz slice beside ORB-SLAM3's output on it, and a 6 s simulated office run, with the
# RGB-D system with and without its dense term, twice each.
#
#   INSPECTMAP_SHARED_DATA=../shared/data inspectmap batch pipelines/batch/small.yaml \
#       --out runs/batch_small --cores 2
name: small
repeats: 2
datasets:
  - name: tum_fr1_xyz_first37_rgbd        # the name of ORB-SLAM3's output folder
    path: ${INSPECTMAP_SHARED_DATA}/tum/rgbd_dataset_freiburg1_xyz
    reference: groundtruth.txt
  - name: office_6s
    simulate: ../../configs/sim/office_desk_handheld.yaml
    duration_s: 6
    reference: groundtruth.txt              # the scenario writes the TUM layout
systems:
  - name: rgbd
    pipeline: track_eval.yaml
    set: [system=rgbd]
  - name: rgbd_dense
    pipeline: track_eval.yaml
    set: [system=rgbd, "track_config=${source_dir}/configs/batch/rgbd_dense.yaml"]
baselines:
  - name: orbslam3
    pattern: ${INSPECTMAP_SHARED_DATA}/baselines/orbslam3/{seq}/CameraTrajectory.txt
compare: {metric: ate_rmse, align: se3}
resources: {threads: 1, mem_mb: 2000, runtime_min: 20}
