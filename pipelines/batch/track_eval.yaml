# One system on one data set, for batches (pipelines/batch/Snakefile): track with
# --system ${system} and ${track_config}, evaluate against ${reference}. The batch sets
# `reference` to the data set's reference; systems set the rest with `set:`.
#
#   inspectmap run pipelines/batch/track_eval.yaml --dataset SIM --out RUN \
#       --set system=wheel-rgbd --set reference=SIM/mav0/state_groundtruth_estimate0/data.csv
name: track_eval
variables:
  system: auto
  track_config: "${source_dir}/configs/batch/track_defaults.yaml"
  reference: "${dataset}/mav0/state_groundtruth_estimate0/data.csv"
  align: se3
stages:
  - name: track
    command: track
    args:
      dataset: "${dataset}"
      system: "${system}"
      config: "${track_config}"
    inputs: ["${dataset}", "${track_config}"]
  - name: eval
    command: eval
    args:
      ref: "${reference}"
      est: "${stage:track}/trajectory.txt"
      align: "${align}"
      interpolate: true
      no-plots: true
    inputs: ["${reference}"]
